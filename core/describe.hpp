// Readable views of a compiled diagram: `terminus check` and `terminus graph`.
#pragma once

#include "core/compiled_diagram.hpp"

#include <string>

namespace terminus {

// Blocks with their shapes in evaluation order, the constants folded at compile
// time, the derivative nodes that der() expanded to, states and logged signals.
std::string describe_evaluation(const CompiledDiagram& compiled);

// Graphviz dot: a node per block, an edge per connection (labelled der for derivative
// connections), subsystem instances as clusters.
std::string graphviz(const CompiledDiagram& compiled);

}  // namespace terminus
