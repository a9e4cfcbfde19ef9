#include "core/evaluate_constant.hpp"

#include "core/compiled_diagram.hpp"

namespace terminus {

Matrix evaluate_constant(Diagram diagram, SignalRef signal) {
  diagram.log("value", signal);
  auto compiled = compile(std::move(diagram));  // compiling evaluates every constant block
  return compiled->signal(compiled->diagram().logs()[0].signal).to_dense();
}

}  // namespace terminus
