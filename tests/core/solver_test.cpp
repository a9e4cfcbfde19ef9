// Solvers against closed-form solutions: empirical order of convergence, adaptive
// accuracy and step control, dense output.
#include "core/solvers/solver.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

using namespace terminus;

namespace {

// A rotation with polynomial forcing, whose solution is elementary:
// x1 = cos(w t) + t^2/2, x2 = -w sin(w t) + t, so x1' = x2 and x2' = -w^2 (x1 - t^2/2) + 1.
class Rotation : public OdeSystem {
 public:
  explicit Rotation(double w) : w_(w) {}
  void derivatives(double t, const Vector& x, Vector& xdot) override {
    xdot[0] = x[1];
    xdot[1] = -w_ * w_ * (x[0] - 0.5 * t * t) + 1.0;
  }
  Vector exact(double t) const {
    Vector x(2);
    x << std::cos(w_ * t) + 0.5 * t * t, -w_ * std::sin(w_ * t) + t;
    return x;
  }

 private:
  double w_;
};

double final_error(const std::string& name, double h, double stop = 2.0) {
  Rotation f(1.5);
  SolverOptions o;
  o.step = h;
  auto s = make_solver(name, o);
  s->start(f, 0.0, f.exact(0.0), stop);
  while (!s->done()) s->step();
  EXPECT_DOUBLE_EQ(s->time(), stop);
  return (s->state() - f.exact(stop)).norm();
}

struct OrderCase {
  const char* name;
  int order;
  double h;
};

class FixedStepOrder : public ::testing::TestWithParam<OrderCase> {};

TEST_P(FixedStepOrder, EmpiricalOrderMatchesTheory) {
  const OrderCase c = GetParam();
  const double e1 = final_error(c.name, c.h), e2 = final_error(c.name, c.h / 2), e3 = final_error(c.name, c.h / 4);
  const double order12 = std::log2(e1 / e2), order23 = std::log2(e2 / e3);
  std::printf("%s: errors %.3g %.3g %.3g, orders %.3f %.3f\n", c.name, e1, e2, e3, order12, order23);
  EXPECT_NEAR(order12, c.order, 0.15) << "errors " << e1 << " " << e2;
  EXPECT_NEAR(order23, c.order, 0.15) << "errors " << e2 << " " << e3;
}

INSTANTIATE_TEST_SUITE_P(Solvers, FixedStepOrder,
                         ::testing::Values(OrderCase{"ode1", 1, 0.01}, OrderCase{"ode2", 2, 0.02},
                                           OrderCase{"ode3", 3, 0.04}, OrderCase{"ode4", 4, 0.05},
                                           OrderCase{"ode5", 5, 0.1}),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(FixedStep, EvaluationsPerStepAreTheStageCount) {
  Rotation f(1.0);
  const std::pair<const char*, int> stages[] = {{"ode1", 1}, {"ode2", 2}, {"ode3", 3}, {"ode4", 4}, {"ode5", 6}, {"ode8", 13}};
  for (auto [name, per_step] : stages) {
    SolverOptions o;
    o.step = 0.1;
    auto s = make_solver(name, o);
    s->start(f, 0.0, f.exact(0.0), 1.0);
    while (!s->done()) s->step();
    EXPECT_EQ(s->stats().steps, 10) << name;
    // one evaluation at the start, then per_step per step (the last of each is at the new point)
    EXPECT_EQ(s->stats().derivative_evaluations, 1 + 10 * per_step) << name;
  }
}

TEST(FixedStep, LastStepLandsOnStopTime) {
  Rotation f(1.0);
  SolverOptions o;
  o.step = 0.3;
  auto s = make_solver("ode4", o);
  s->start(f, 0.0, f.exact(0.0), 1.0);
  while (!s->done()) s->step();
  EXPECT_EQ(s->stats().steps, 4);  // 0.3, 0.6, 0.9, 1.0
  EXPECT_DOUBLE_EQ(s->time(), 1.0);
}

class Adaptive : public ::testing::TestWithParam<const char*> {};

TEST_P(Adaptive, ErrorFollowsTolerance) {
  Rotation f(3.0);
  double previous = 1;
  for (double tol : {1e-4, 1e-7, 1e-10}) {
    SolverOptions o;
    o.rtol = tol;
    o.atol = tol;
    auto s = make_solver(GetParam(), o);
    s->start(f, 0.0, f.exact(0.0), 5.0);
    double worst = 0;
    while (!s->done()) {
      s->step();
      worst = std::max(worst, (s->state() - f.exact(s->time())).norm());
    }
    EXPECT_DOUBLE_EQ(s->time(), 5.0);
    // global error within a modest multiple of the tolerance, and shrinking with it
    EXPECT_LT(worst, 300 * tol) << GetParam() << " tol " << tol;
    EXPECT_LT(worst, previous);
    previous = worst;
    EXPECT_GT(s->stats().steps, 5);
  }
}

TEST_P(Adaptive, DenseOutputIsAccurateInsideSteps) {
  Rotation f(3.0);
  SolverOptions o;
  o.rtol = 1e-8;
  o.atol = 1e-8;
  auto s = make_solver(GetParam(), o);
  s->start(f, 0.0, f.exact(0.0), 5.0);
  double worst = 0;
  Vector x;
  while (!s->done()) {
    s->step();
    for (double frac : {0.25, 0.5, 0.75}) {
      double t = s->previous_time() + frac * (s->time() - s->previous_time());
      s->interpolate(t, x);
      worst = std::max(worst, (x - f.exact(t)).norm());
    }
  }
  EXPECT_LT(worst, std::string(GetParam()) == "ode45" ? 1e-6 : 1e-5);
}

TEST_P(Adaptive, RejectsStepsOnASharpTransient) {
  // x' = -50 (x - cos t): a fast transient, then slow tracking; a large initial step must be rejected.
  struct Stiffish : OdeSystem {
    void derivatives(double t, const Vector& x, Vector& xdot) override { xdot[0] = -50 * (x[0] - std::cos(t)); }
  } f;
  SolverOptions o;
  o.rtol = 1e-6;
  o.atol = 1e-9;
  o.initial_step = 0.5;
  auto s = make_solver(GetParam(), o);
  s->start(f, 0.0, Vector::Constant(1, 5.0), 2.0);
  while (!s->done()) s->step();
  EXPECT_GT(s->stats().rejected_steps, 0);
  // exact: x = c e^{-50 t} + (2500 cos t + 50 sin t)/2501
  const double particular = (2500 * std::cos(2.0) + 50 * std::sin(2.0)) / 2501;
  const double c = 5.0 - 2500.0 / 2501;
  EXPECT_NEAR(s->state()[0], c * std::exp(-100.0) + particular, 1e-5);
}

INSTANTIATE_TEST_SUITE_P(Solvers, Adaptive, ::testing::Values("ode23", "ode45"),
                         [](const auto& info) { return std::string(info.param); });

TEST(Adaptive, Ode45IsFifthOrderAtFixedStepsToo) {
  // ode5 (fixed) and ode45 share the Dormand–Prince tableau: same state after the same steps.
  Rotation f(1.0);
  SolverOptions o;
  o.step = 0.1;
  auto fixed = make_solver("ode5", o);
  o.initial_step = 0.1;
  o.max_step = 0.1;
  o.rtol = 1e3;  // accept every step
  o.atol = 1e3;
  auto adaptive = make_solver("ode45", o);
  fixed->start(f, 0.0, f.exact(0.0), 1.0);
  adaptive->start(f, 0.0, f.exact(0.0), 1.0);
  fixed->step();
  adaptive->step();
  EXPECT_DOUBLE_EQ(fixed->time(), adaptive->time());
  EXPECT_LT((fixed->state() - adaptive->state()).norm(), 1e-15);
}

TEST(SolverFactory, RejectsUnknownNamesAndBadOptions) {
  SolverOptions o;
  EXPECT_THROW(make_solver("ode99", o), std::invalid_argument);
  o.step = 0;
  EXPECT_THROW(make_solver("ode4", o), std::invalid_argument);
  o.step = -1;
  EXPECT_THROW(make_solver("ode1", o), std::invalid_argument);
  SolverOptions a;
  a.rtol = 0;
  EXPECT_THROW(make_solver("ode45", a), std::invalid_argument);
}

}  // namespace
