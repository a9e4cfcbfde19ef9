// ode2: Heun's method (the explicit trapezoidal rule), order 2, two evaluations a step
// (Hairer, Nørsett & Wanner, Solving ODEs I, II.1).
#include "core/solvers/runge_kutta.hpp"

namespace terminus {
namespace {

const ButcherTableau heun{.order = 2, .c = {0.0, 1.0}, .a = {{}, {1.0}}, .b = {0.5, 0.5}};

TERMINUS_REGISTER_SOLVER(runge_kutta_solver("ode2", "Heun, order 2, fixed step", heun, false));

}  // namespace
}  // namespace terminus
