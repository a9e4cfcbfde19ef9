// ode5 and ode45: Dormand & Prince's 5(4) pair (J. Comput. Appl. Math. 6, 1980), FSAL, six
// evaluations a step; ode45 is the first solver to try on a non-stiff problem, as in MATLAB,
// with MATLAB's fourth-order continuous extension for output between steps.
#include "core/solvers/runge_kutta.hpp"

namespace terminus {
namespace {

const ButcherTableau dormand_prince{
    .order = 5,
    .c = {0.0, 1.0 / 5, 3.0 / 10, 4.0 / 5, 8.0 / 9, 1.0, 1.0},
    .a = {{},
          {1.0 / 5},
          {3.0 / 40, 9.0 / 40},
          {44.0 / 45, -56.0 / 15, 32.0 / 9},
          {19372.0 / 6561, -25360.0 / 2187, 64448.0 / 6561, -212.0 / 729},
          {9017.0 / 3168, -355.0 / 33, 46732.0 / 5247, 49.0 / 176, -5103.0 / 18656},
          {35.0 / 384, 0.0, 500.0 / 1113, 125.0 / 192, -2187.0 / 6784, 11.0 / 84}},
    .b = {35.0 / 384, 0.0, 500.0 / 1113, 125.0 / 192, -2187.0 / 6784, 11.0 / 84, 0.0},
    .b_embedded = {5179.0 / 57600, 0.0, 7571.0 / 16695, 393.0 / 640, -92097.0 / 339200, 187.0 / 2100, 1.0 / 40},
    .error_order = 4,
    .first_same_as_last = true,
    .dense = {{1.0, -183.0 / 64, 37.0 / 12, -145.0 / 128},
              {0.0, 0.0, 0.0, 0.0},
              {0.0, 1500.0 / 371, -1000.0 / 159, 1000.0 / 371},
              {0.0, -125.0 / 32, 125.0 / 12, -375.0 / 64},
              {0.0, 9477.0 / 3392, -729.0 / 106, 25515.0 / 6784},
              {0.0, -11.0 / 7, 11.0 / 3, -55.0 / 28},
              {0.0, 3.0 / 2, -4.0, 5.0 / 2}}};

TERMINUS_REGISTER_SOLVER(runge_kutta_solver("ode5", "Dormand-Prince, order 5, fixed step", dormand_prince, false));
TERMINUS_REGISTER_SOLVER(runge_kutta_solver("ode45", "Dormand-Prince 5(4), adaptive, with MATLAB's continuous extension",
                                            dormand_prince, true));

}  // namespace
}  // namespace terminus
