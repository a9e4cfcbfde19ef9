// The value of one signal of a diagram of constant blocks, for the front end's parameters and
// constant expressions. They are evaluated by the same blocks (and the same shape rules and
// errors) as signals are, so `kron(eye(2), A)` means the same in a parameter as in the network.
#pragma once

#include "core/diagram.hpp"

namespace terminus {

// Throws DiagramError as the compiler does (a shape mismatch, a singular matrix).
Matrix evaluate_constant(Diagram diagram, SignalRef signal);

}  // namespace terminus
