// `terminus generate`: a compiled diagram as a standalone C++17 model for a controller, which
// depends on Eigen alone (and on the libraries of the blocks that need them, KDL for a robot):
//   NAME.hpp, NAME.cpp       the model: NAME_initialize(model, params), NAME_step(model),
//                            NAME_terminate(model); the logged signals as fixed-size Eigen members
//   NAME_main.cpp            a driver that runs it and writes the CSV `terminus run --out` writes
//   CMakeLists.txt           both, with the compile options the bitwise comparison assumes
//   kernels/*.hpp     the kernels the blocks' code calls, the engine's own
// Each block writes its own code (Block::emit); the generator lays out the buffers, folds the
// constants, orders the nodes as the engine does and writes the diagram's fixed-step
// Runge-Kutta method from its tableau. After NAME_initialize nothing allocates and nothing
// throws: a fault is a status naming the block.
#pragma once

#include "core/compiled_diagram.hpp"
#include "core/settings.hpp"

#include <string>
#include <vector>

namespace terminus {

struct GeneratedFile {
  std::string path;  // relative to the output folder
  std::string text;
};

// `name` must be a C++ identifier. Throws DiagramError naming, with its place, each block that
// has no generated code and what else the generator does not support (sparse signals,
// algebraic loops, discrete rates); std::invalid_argument for a solver other than a fixed-step
// Runge-Kutta method.
std::vector<GeneratedFile> generate_code(CompiledDiagram& diagram, const SimulationSettings& settings, const std::string& name,
                                         const std::string& source = "");

}  // namespace terminus
