// ode1: the forward Euler method, order 1. One evaluation a step: for a quick look at a
// diagram, or to compare with an Euler-discretised model; too inaccurate for results
// (Hairer, Nørsett & Wanner, Solving ODEs I, II.1).
#include "core/solvers/runge_kutta.hpp"

namespace terminus {
namespace {

const ButcherTableau euler{.order = 1, .c = {0.0}, .a = {{}}, .b = {1.0}};

TERMINUS_REGISTER_SOLVER(runge_kutta_solver("ode1", "forward Euler, order 1, fixed step", euler, false));

}  // namespace
}  // namespace terminus
