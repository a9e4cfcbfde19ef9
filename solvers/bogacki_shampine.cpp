// ode3 and ode23: Bogacki & Shampine's 3(2) pair (Appl. Math. Lett. 2, 1989), FSAL, three
// evaluations a step. ode23 suits loose tolerances and mildly stiff problems, as in MATLAB.
#include "core/solvers/runge_kutta.hpp"

namespace terminus {
namespace {

const ButcherTableau bogacki_shampine{.order = 3,
                                      .c = {0.0, 0.5, 0.75, 1.0},
                                      .a = {{}, {0.5}, {0.0, 0.75}, {2.0 / 9, 1.0 / 3, 4.0 / 9}},
                                      .b = {2.0 / 9, 1.0 / 3, 4.0 / 9, 0.0},
                                      .b_embedded = {7.0 / 24, 1.0 / 4, 1.0 / 3, 1.0 / 8},
                                      .error_order = 2,
                                      .first_same_as_last = true};

TERMINUS_REGISTER_SOLVER(runge_kutta_solver("ode3", "Bogacki-Shampine, order 3, fixed step", bogacki_shampine, false));
TERMINUS_REGISTER_SOLVER(runge_kutta_solver("ode23", "Bogacki-Shampine 3(2), adaptive; cubic Hermite dense output",
                                            bogacki_shampine, true));

}  // namespace
}  // namespace terminus
