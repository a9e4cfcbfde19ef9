// Continuous blocks against closed-form solutions: integrator (with limits), state
// space and transfer function step responses.
#include "tests/support/block_harness.hpp"
#include "tests/support/derivative_samples.hpp"
#include "tests/support/diagram_helpers.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

using namespace terminus;
using namespace terminus::testing;
using ::testing::HasSubstr;

namespace {

// Samples for the derivative-rule check (tests/support/derivative_samples.hpp).
TERMINUS_DERIVATIVE_SAMPLES(
    {"integrator", "x = integrator([cos(t); x(1)*x(2)], initial = [1; 0.5])\ny = x", true},
    {"state_space", "y = state_space(w, A = [0, 1; -2, -0.3], B = [1, 0; 0, 1], C = [1, 1], D = [0.5, 0], initial = [1; 0])", true},
    {"transfer_fcn", "y = transfer_fcn(sin(2*t), num = [1, 3], den = [1, 2, 5])", true});

Matrix m2(double a, double b, double c, double d) { return (Matrix(2, 2) << a, b, c, d).finished(); }

double final_value(const RunResult& r, const std::string& name, int element = 0) {
  const LogChannel* c = r.log.find(name);
  return c->values[(c->samples() - 1) * c->shape.size() + element];
}

// state_space alone at a given state: dx/dt = A x + B u, y = C x + D u, der(y) = C dx/dt + D du.
TEST(StateSpace, AloneAtAGivenState) {
  const Matrix a = (Matrix(2, 2) << 0, 1, -2, -0.3).finished(), b = (Matrix(2, 1) << 0, 1).finished();
  const Matrix c = (Matrix(1, 2) << 1, 0.5).finished(), d = Matrix::Constant(1, 1, 0.25);
  BlockHarness h("state_space", {{"A", a}, {"B", b}, {"C", c}, {"D", d}});
  const Vector x = (Vector(2) << 0.4, -1).finished();
  const Matrix u = Matrix::Constant(1, 1, 2.0), du = Matrix::Constant(1, 1, -3.0);
  h.state(x).input("u", u, {du});
  const Vector xdot = a * x + b * u;
  EXPECT_LT((h.state_derivative() - xdot).norm(), 1e-15);
  EXPECT_NEAR(h.output()(0), (c * x + d * u)(0), 1e-15);
  EXPECT_NEAR(h.output("y", 1)(0), (c * xdot + d * du)(0), 1e-15);
}

// integrator alone: y = x, dx/dt = u; its initial state fills the input's shape.
TEST(Integrator, AloneIsItsStateAndItsInputIsTheRate) {
  BlockHarness h("integrator", {{"initial", Matrix::Constant(1, 1, 1.5)}});
  h.input("u", m2(1, 2, 3, 4));
  EXPECT_EQ(h.output(), Matrix::Constant(2, 2, 1.5));
  EXPECT_EQ(h.state_derivative(), (Vector(4) << 1, 3, 2, 4).finished());  // column-major, as the engine stacks it
}

TEST(Integrator, IntegratesMatrices) {
  auto r = run_text("X = integrator([cos(t), 1; 2*t, 0], initial = [0, 1; 2, 3])\nlog X\nsimulate stop = 2, solver = ode4, step = 1e-3\n");
  EXPECT_NEAR(final_value(r, "X", 0), std::sin(2.0), 1e-12);
  EXPECT_NEAR(final_value(r, "X", 1), 2 + 4.0, 1e-12);  // X(2,1) = 2 + t^2
  EXPECT_NEAR(final_value(r, "X", 2), 1 + 2.0, 1e-12);
  EXPECT_NEAR(final_value(r, "X", 3), 3.0, 1e-15);
}

TEST(Integrator, LimitsHoldTheStateAndRelease) {
  // x' = cos(t) from 0, held at 0.5: x = sin t until sin t = 0.5, then 0.5 until cos t < 0.
  auto r = run_text("x = integrator(cos(t), initial = 0, lower = -1, upper = 0.5)\nlog x\n"
                    "simulate stop = 2.5, solver = ode4, step = 1e-4\n");
  const LogChannel* x = r.log.find("x");
  for (Index i = 0; i < x->samples(); ++i) {
    const double t = r.log.times[i];
    const double expected = t < M_PI / 6 ? std::sin(t) : t < M_PI / 2 ? 0.5 : 0.5 - (1 - std::sin(t));
    EXPECT_NEAR(x->values[i], expected, 2e-4) << "t = " << t;
  }
  EXPECT_THAT(compile_error("x = integrator(1, initial = 2, upper = 1)\n"), HasSubstr("initial value lies outside"));
}

// A limit may be written as -inf or inf (LANGUAGE.md: "inf ... for parameters such as limits").
TEST(Integrator, ALimitOfInfinityIsNoLimit) {
  auto r = run_text("x = integrator(1, initial = 0, lower = -inf, upper = 2)\ny = integrator(-1, initial = 0, lower = -inf, upper = inf)\n"
                    "log x, y\nsimulate stop = 3, solver = ode4, step = 0.1\n");
  EXPECT_DOUBLE_EQ(r.log.find("x")->values.back(), 2.0);  // rose at rate 1, held at 2 from t = 2
  EXPECT_NEAR(r.log.find("y")->values.back(), -3.0, 1e-12);
  EXPECT_THAT(compile_error("x = integrator(1, lower = inf - inf)\n"), HasSubstr("NaN"));
}

TEST(StateSpace, FirstOrderLagStepResponse) {
  // x' = -2x + u, y = 3x + u, u = 1: y = 3/2 (1 - e^{-2t}) + 1
  auto r = run_text("y = state_space(1 + 0*t, A = -2, B = 1, C = 3, D = 1)\nlog y\nsimulate stop = 1.5, solver = ode5, step = 1e-3\n");
  EXPECT_NEAR(final_value(r, "y"), 1.5 * (1 - std::exp(-3.0)) + 1, 1e-12);
}

TEST(StateSpace, WithoutDirectFeedthroughItBreaksALoop) {
  // u = -y through a strictly proper system is no algebraic loop: x' = -x - x, y = x
  auto r = run_text("y = state_space(-y, A = -1, B = 1, C = 1, initial = 1)\nlog y\nsimulate stop = 1, solver = ode4, step = 1e-3\n");
  EXPECT_NEAR(final_value(r, "y"), std::exp(-2.0), 1e-11);
}

TEST(TransferFunction, SecondOrderStepResponse) {
  // H(s) = (s + 3)/(s^2 + 2 s + 5), unit step: y = 3/5 - e^{-t} (3/5 cos 2t - 1/5 sin 2t)
  auto r = run_text("y = transfer_fcn(1 + 0*t, num = [1, 3], den = [1, 2, 5])\nlog y\nsimulate stop = 3, solver = ode5, step = 1e-3\n");
  const double t = 3;
  EXPECT_NEAR(final_value(r, "y"), 0.6 - std::exp(-t) * (0.6 * std::cos(2 * t) - 0.2 * std::sin(2 * t)), 1e-11);
  EXPECT_THAT(compile_error("y = transfer_fcn(t, num = [1, 2, 3], den = [1, 2])\n"), HasSubstr("must be proper"));
}

}  // namespace

namespace {

TEST(Integrator, ExternalResetRestartsFromTheInitialValue) {
  // x' = 1 from 0, reset when -cos(pi t) rises through zero (t = 0.5, 2.5, 4.5):
  // x = t before the first reset, (t - 0.5) mod 2 after
  auto r = run_text("x = integrator(1, -cos(pi*t), initial = 0, reset = \"rising\")\nlog x\n"
                    "simulate stop = 5, solver = ode4, step = 0.01\n");
  ASSERT_EQ(r.summary.status, RunStatus::completed) << r.summary.message;
  const LogChannel* x = r.log.find("x");
  for (Index i = 0; i < x->samples(); ++i) {
    const double t = r.log.times[i];
    if (std::abs(std::fmod(t, 2.0) - 0.5) < 0.02) continue;  // the reset lands on the first step past the crossing
    const double expected = t < 0.5 ? t : std::fmod(t - 0.5, 2.0);
    EXPECT_NEAR(x->values[i], expected, 0.011) << "t = " << t;
  }
  EXPECT_NEAR(final_value(r, "x"), 0.5, 0.011);
  double resets = 0;
  for (const auto& s : r.compiled->diagram().block(r.compiled->diagram().find("x")).block->statistics())
    if (s.name == "resets") resets = s.value;
  EXPECT_EQ(resets, 3);
}

}  // namespace
