// ode4: the classic fourth-order Runge–Kutta method, four evaluations a step: Simulink's
// default fixed-step solver (Hairer, Nørsett & Wanner, Solving ODEs I, II.1).
#include "core/solvers/runge_kutta.hpp"

namespace terminus {
namespace {

const ButcherTableau classic_rk4{.order = 4,
                                 .c = {0.0, 0.5, 0.5, 1.0},
                                 .a = {{}, {0.5}, {0.0, 0.5}, {0.0, 0.0, 1.0}},
                                 .b = {1.0 / 6, 1.0 / 3, 1.0 / 3, 1.0 / 6}};

TERMINUS_REGISTER_SOLVER(runge_kutta_solver("ode4", "classic Runge-Kutta, order 4, fixed step", classic_rk4, false));

}  // namespace
}  // namespace terminus
