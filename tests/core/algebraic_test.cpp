// Algebraic constraints (the `algebraic` block, core/algebraic_solve): index-1 DAEs with
// closed-form solutions under explicit solvers (Newton's iteration on g at each evaluation) and
// under radau5 (z as unknowns of its own), what is logged changing nothing, and the located
// errors for a constraint that does not determine z.
#include "core/error.hpp"
#include "core/language/front_end.hpp"
#include "core/solvers/solver.hpp"
#include "tests/support/derivative_samples.hpp"
#include "tests/support/diagram_helpers.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

using namespace terminus;
using namespace terminus::testing;
using ::testing::HasSubstr;

namespace {

// der() of a constraint's output is not available (tests/support/derivative_samples.hpp).
TERMINUS_DERIVATIVE_SAMPLES({"algebraic", "y = algebraic(y^3 + y - s, initial = 0.3)", false, true});

RunResult run_with(const std::string& text, const std::string& solver, double log_step = 0) {
  auto loaded = language::load_diagram_text("test.tdl", text);
  loaded.settings.solver = solver;
  loaded.settings.solver_options.rtol = 1e-8;
  loaded.settings.solver_options.atol = 1e-10;
  loaded.settings.solver_options.step = 1e-3;
  loaded.settings.log_step = log_step;
  return run_loaded(std::move(loaded));
}

// x' = -z with 0 = z^3 + z - x^3 - x, whose one real root is z = x: x = z = exp(-t).
const char* const cubic =
    "x = integrator(-z, initial = 1)\n"
    "z = algebraic(z^3 + z - x^3 - x, initial = 2)\n"
    "log x\nlog z\n"
    "simulate stop = 2\n";

TEST(Algebraic, ANonlinearIndexOneDaeMatchesItsClosedFormUnderEverySolverKind) {
  for (const char* solver : {"ode45", "ode4", "radau5"}) {
    const RunResult r = run_with(cubic, solver);
    ASSERT_EQ(r.summary.status, RunStatus::completed) << solver << ": " << r.summary.message;
    const LogChannel& x = *r.log.find("x");
    const LogChannel& z = *r.log.find("z");
    double worst = 0;
    for (size_t k = 0; k < r.log.times.size(); ++k) {
      const double exact = std::exp(-r.log.times[k]);
      worst = std::max({worst, std::abs(x.sample(k)(0) - exact), std::abs(z.sample(k)(0) - exact)});
    }
    EXPECT_LT(worst, 2e-8) << solver;
    // the logged z at t = 0 solves the constraint (to the solve's 1e-10), not the guess 2
    EXPECT_NEAR(z.sample(0)(0), 1.0, 1e-10) << solver;
  }
}

// A linear constraint with a time-varying right-hand side: A z = b(t), A = [2 1; 1 3],
// b = [sin t; cos t], so z = A^-1 b = [3 sin t - cos t; -sin t + 2 cos t] / 5, and
// x' = z1 + z2 gives x = (2 (1 - cos t) + sin t) / 5.
TEST(Algebraic, AVectorConstraintSolvesALinearSystemThatMovesWithTime) {
  const std::string text =
      "param A = [2, 1; 1, 3]\n"
      "z = algebraic(A*z - [sin(t); cos(t)], initial = [0; 0])\n"
      "x = integrator(z(1) + z(2))\n"
      "log x\nlog z\nsimulate stop = 3\n";
  for (const char* solver : {"ode45", "radau5"}) {
    const RunResult r = run_with(text, solver);
    ASSERT_EQ(r.summary.status, RunStatus::completed) << solver << ": " << r.summary.message;
    const double t = r.log.times.back();
    EXPECT_NEAR(r.log.find("x")->sample(r.log.times.size() - 1)(0), (2 * (1 - std::cos(t)) + std::sin(t)) / 5, 1e-8) << solver;
    const Matrix z = r.log.find("z")->sample(r.log.times.size() - 1);
    EXPECT_NEAR(z(0), (3 * std::sin(t) - std::cos(t)) / 5, 1e-9) << solver;
    EXPECT_NEAR(z(1), (-std::sin(t) + 2 * std::cos(t)) / 5, 1e-9) << solver;
  }
}

bool bitwise_equal(const Matrix& a, const Matrix& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<size_t>(a.size())) == 0;
}

TEST(Algebraic, WhatIsLoggedChangesNoStepForEverySolver) {
  for (const std::string& solver : solver_names()) {
    const RunResult every = run_with(cubic, solver);
    const RunResult grid = run_with(cubic, solver, 0.37);
    ASSERT_EQ(every.summary.status, RunStatus::completed) << solver << ": " << every.summary.message;
    ASSERT_EQ(grid.summary.status, RunStatus::completed) << solver << ": " << grid.summary.message;
    EXPECT_EQ(grid.summary.stats.steps, every.summary.stats.steps) << solver;
    EXPECT_EQ(grid.summary.stats.derivative_evaluations, every.summary.stats.derivative_evaluations) << solver;
    const LogChannel& a = *every.log.find("x");
    const LogChannel& b = *grid.log.find("x");
    EXPECT_TRUE(bitwise_equal(a.sample(a.samples() - 1), b.sample(b.samples() - 1))) << solver;
  }
}

TEST(Algebraic, AConstraintThatDoesNotReadItsUnknownIsALocatedError) {
  const RunResult r = run_with("x = integrator(-z, initial = 1)\nz = algebraic(x - 2)\nlog x\nsimulate stop = 1\n", "ode45");
  EXPECT_EQ(r.summary.status, RunStatus::failed);
  EXPECT_THAT(r.summary.message, HasSubstr("algebraic 'z' (test.tdl:2)"));
  EXPECT_THAT(r.summary.message, HasSubstr("dg/dz is singular"));
  EXPECT_THAT(r.summary.message, HasSubstr("max |g| = 1"));
  EXPECT_EQ(r.summary.end_time, 0.0);
}

TEST(Algebraic, AConstraintWithoutARealRootIsALocatedError) {
  const RunResult r = run_with("z = algebraic(z^2 + 1, initial = 0.5)\nx = integrator(z)\nlog x\nsimulate stop = 1\n", "radau5");
  EXPECT_EQ(r.summary.status, RunStatus::failed);
  EXPECT_THAT(r.summary.message, HasSubstr("algebraic 'z' (test.tdl:1)"));
  EXPECT_THAT(r.summary.message, ::testing::AnyOf(HasSubstr("did not converge"), HasSubstr("singular")));
}

TEST(Algebraic, MoreUnknownsThanTheDenseNewtonMatrixAllowsIsALocatedError) {
  EXPECT_THAT(compile_error("z = algebraic(z - ones(5000, 1), initial = zeros(5000, 1))\nlog z\n"),
              HasSubstr("test.tdl:1:5: error: the algebraic constraints have 5000 unknowns, over the limit of 4000"));
}

TEST(Algebraic, ItsResidualMustHaveTheUnknownsShape) {
  EXPECT_THAT(compile_error("z = algebraic([z; 1], initial = [0; 0])\nlog z\n"),
              HasSubstr("the residual must have the unknown's shape, 2x1"));
}

// Algebraic loops, cut by the compiler and solved as constraints on the cut signal.
TEST(AlgebraicLoop, ALinearLoopGivesTheSolutionOfItsLinearSystem) {
  // x = A x + b: x = (I - A)^-1 b, with (I - A)^-1 = [0.7, 0.2; -0.1, 0.5] / 0.37
  const std::string text =
      "param A = [0.5, 0.2; -0.1, 0.3]\n"
      "x = A*x + [sin(t); 1]\n"
      "q = integrator(x(1))\n"
      "log x\nlog q\nsimulate stop = 2\n";
  for (const char* solver : {"ode45", "radau5"}) {
    const RunResult r = run_with(text, solver);
    ASSERT_EQ(r.summary.status, RunStatus::completed) << solver << ": " << r.summary.message;
    ASSERT_EQ(r.compiled->notes().size(), 1u);
    EXPECT_THAT(r.compiled->notes()[0].message, HasSubstr("solved as an algebraic constraint on"));
    const LogChannel& x = *r.log.find("x");
    for (size_t k = 0; k < r.log.times.size(); ++k) {
      const double s = std::sin(r.log.times[k]);
      EXPECT_NEAR(x.sample(k)(0), (0.7 * s + 0.2) / 0.37, 1e-10) << solver;
      EXPECT_NEAR(x.sample(k)(1), (-0.1 * s + 0.5) / 0.37, 1e-10) << solver;
    }
    // q = integral of x1 = (0.7 (1 - cos t) + 0.2 t) / 0.37
    const double t = r.log.times.back();
    EXPECT_NEAR(r.log.find("q")->sample(r.log.times.size() - 1)(0), (0.7 * (1 - std::cos(t)) + 0.2 * t) / 0.37, 1e-7) << solver;
  }
}

// y = cos(y) + t by bisection, independently of Newton's iteration.
double cosine_fixed_point(double t) {
  double low = t - 1, high = t + 1;  // cos(y) + t - y changes sign in [t - 1, t + 1]
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (low + high);
    (std::cos(mid) + t - mid > 0 ? low : high) = mid;
  }
  return 0.5 * (low + high);
}

TEST(AlgebraicLoop, ANonlinearLoopGivesItsRootAndRejectsAsBeforeWhenAskedTo) {
  const std::string text = "y = cos(y) + t\nlog y\nsimulate stop = 1\n";
  const RunResult r = run_with(text, "ode45");
  ASSERT_EQ(r.summary.status, RunStatus::completed) << r.summary.message;
  const LogChannel& y = *r.log.find("y");
  // to the solve's tolerance, 1e-10 of |y| and of the largest unknown
  EXPECT_NEAR(y.sample(0)(0), 0.7390851332151607, 2e-10);  // the Dottie number, cos(y) = y
  for (size_t k = 0; k < r.log.times.size(); ++k) EXPECT_NEAR(y.sample(k)(0), cosine_fixed_point(r.log.times[k]), 2e-10);
  EXPECT_THAT(compile_error(text + "simulate algebraic_loops = error\n"), HasSubstr("error: algebraic loop through 2 blocks"));
}

// A loop through a 3x1 and a 1x1 signal is cut at the 1x1 one: one unknown, not three.
// s = 0.1 [1 1 1] v with v = [1; 2; 3] s + 1: s = 0.3 / (1 - 0.6) = 0.75.
TEST(AlgebraicLoop, TheCutIsTheLoopsSmallestSignal) {
  const RunResult r = run_with("v = [1; 2; 3]*s + [1; 1; 1]\ns = 0.1*([1, 1, 1]*v)\nlog v\nsimulate stop = 1\n", "ode45");
  ASSERT_EQ(r.summary.status, RunStatus::completed) << r.summary.message;
  EXPECT_EQ(r.summary.algebraic_unknowns, 1);
  const Matrix v = r.log.find("v")->sample(0);
  EXPECT_NEAR(v(0), 1.75, 1e-12);
  EXPECT_NEAR(v(1), 2.5, 1e-12);
  EXPECT_NEAR(v(2), 3.25, 1e-12);
}

// Several loops, two of them sharing blocks: every loop is cut (each loop at least once) and
// each answer is its linear system's. x = x/2 + y/4 + 1, y = x/4 + y/2 + 2: x = 16/3, y = 20/3.
TEST(AlgebraicLoop, EveryLoopOfADiagramIsCutAndSolved) {
  const RunResult r = run_with(
      "a = cos(a) + t\nb = 0.5*b + 1\nx = 0.5*x + 0.25*y + 1\ny = 0.25*x + 0.5*y + 2\nlog a, b, x, y\nsimulate stop = 1\n", "ode45");
  ASSERT_EQ(r.summary.status, RunStatus::completed) << r.summary.message;
  EXPECT_GE(r.compiled->notes().size(), 4u);
  EXPECT_EQ(r.summary.algebraic_unknowns, static_cast<long>(r.compiled->notes().size()));
  EXPECT_NEAR(r.log.find("a")->sample(0)(0), 0.7390851332151607, 2e-10);
  EXPECT_NEAR(r.log.find("b")->sample(0)(0), 2, 1e-12);
  EXPECT_NEAR(r.log.find("x")->sample(0)(0), 16.0 / 3, 1e-12);
  EXPECT_NEAR(r.log.find("y")->sample(0)(0), 20.0 / 3, 1e-12);
}

}  // namespace
