// ode8 (Prince & Dormand's RK8(7)13M, eighth-order formula) against a closed-form solution.
#include "core/solvers/solver.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

using namespace terminus;

namespace {

// x' = 1 + x^2, x(0) = 0: x = tan t, non-linear, with derivatives that grow towards pi/2,
// so that on [0, 1.3] the global error stays far above rounding while the order shows.
class Tangent : public OdeSystem {
 public:
  void derivatives(double, const Vector& x, Vector& xdot) override { xdot[0] = 1 + x[0] * x[0]; }
};

double relative_error(int steps) {
  const double stop = 1.3;
  Tangent f;
  SolverOptions o;
  o.step = stop / steps;
  auto s = make_solver("ode8", o);
  s->start(f, 0.0, Vector::Zero(1), stop);
  while (!s->done()) s->step();
  EXPECT_DOUBLE_EQ(s->time(), stop);
  EXPECT_EQ(s->stats().steps, steps);
  return std::abs(s->state()[0] - std::tan(stop)) / std::tan(stop);
}

TEST(Ode8, EmpiricalOrderIsEight) {
  const double e1 = relative_error(16), e2 = relative_error(32), e3 = relative_error(64);
  const double order12 = std::log2(e1 / e2), order23 = std::log2(e2 / e3);
  std::printf("ode8: relative errors %.3g %.3g %.3g, orders %.3f %.3f\n", e1, e2, e3, order12, order23);
  EXPECT_NEAR(order12, 8.0, 0.3);
  EXPECT_NEAR(order23, 8.0, 0.3);
  EXPECT_LT(e1, 1e-9);
}

TEST(Ode8, IsFixedStepAndReadsOnlyItsStep) {
  const SolverInfo& info = solver_info("ode8");
  EXPECT_FALSE(info.adaptive);
  EXPECT_FALSE(info.implicit);
  EXPECT_EQ(info.order, 8);
  EXPECT_EQ(info.settings, (std::vector<std::string>{"step", "max_steps"}));
}

}  // namespace
