// der() through the graph, against analytic derivatives: the paper's matrices, a
// signal through an integrator and a solve, nested orders, and what `check` shows.
#include "tests/support/cli.hpp"
#include "tests/support/diagram_helpers.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

using namespace terminus;
using namespace terminus::testing;
using ::testing::HasSubstr;

namespace {

TEST(Der, InverseExampleMatrixToRounding) {
  // A = [sin 3t, cos 3t; -cos 3t, sin 3t]: dA/dt = 3 [cos 3t, -sin 3t; sin 3t, cos 3t]
  for (double t : {0.0, 0.37, 2.9}) {
    Matrix d = evaluate_logged("A = [sin(3*t), cos(3*t); -cos(3*t), sin(3*t)]\nlog der(A)\n", "der(A)", t);
    Matrix expected(2, 2);
    expected << 3 * std::cos(3 * t), -3 * std::sin(3 * t), 3 * std::sin(3 * t), 3 * std::cos(3 * t);
    EXPECT_LT((d - expected).cwiseAbs().maxCoeff(), 4 * std::numeric_limits<double>::epsilon()) << "t = " << t;
  }
}

TEST(Der, LeftInverseGramMatrixMatchesTheAnalyticDerivative) {
  // A = [cos t, sin t; sin t, -cos t; cos t, sin t]: A'A = [1 + cos^2 t, sin t cos t; sin t cos t, 1 + sin^2 t]
  // so d(A'A)/dt = [-sin 2t, cos 2t; cos 2t, sin 2t], and dA'/dt = [-sin t, cos t, -sin t; cos t, sin t, cos t].
  const std::string A = "A = [cos(t), sin(t); sin(t), -cos(t); cos(t), sin(t)]\nG = A'*A\nlog G, der(G), der(A')\n";
  for (double t : {0.0, 0.8, 2.2}) {
    Matrix g(2, 2), dg(2, 2), dat(2, 3);
    g << 1 + std::cos(t) * std::cos(t), std::sin(t) * std::cos(t), std::sin(t) * std::cos(t), 1 + std::sin(t) * std::sin(t);
    dg << -std::sin(2 * t), std::cos(2 * t), std::cos(2 * t), std::sin(2 * t);
    dat << -std::sin(t), std::cos(t), -std::sin(t), std::cos(t), std::sin(t), std::cos(t);
    EXPECT_LT((evaluate_logged(A, "G", t) - g).norm(), 1e-15);
    EXPECT_LT((evaluate_logged(A, "der(G)", t) - dg).norm(), 1e-15) << "t = " << t;
    EXPECT_LT((evaluate_logged(A, "der(A')", t) - dat).norm(), 1e-15);
  }
}

TEST(Der, ThroughAnIntegratorAndASolve) {
  // x' = [1; t] from 0 gives x = [t; t^2/2]; y = M \ x with M = [2, t; 0, 1]:
  // y = [(t - t^3/2)/2; t^2/2], so dy/dt = [(1 - 3t^2/2)/2; t] and d2y/dt2 = [-3t/2; 1].
  const std::string text = "x = integrator([1; t], initial = [0; 0])\nM = [2, t; 0, 1]\ny = M \\ x\nlog y, der(y), der(y, 2)\n"
                           "simulate stop = 1.3, solver = ode4, step = 0.01\n";
  auto r = run_text(text);
  ASSERT_EQ(r.summary.status, RunStatus::completed);
  const Index last = r.log.channels[0].samples() - 1;
  const double t = r.log.times[last];
  Matrix y = r.log.find("y")->sample(last), dy = r.log.find("der(y)")->sample(last), d2y = r.log.find("der(y, 2)")->sample(last);
  EXPECT_NEAR(y(0), (t - t * t * t / 2) / 2, 1e-12);  // ode4 integrates these polynomials exactly
  EXPECT_NEAR(y(1), t * t / 2, 1e-12);
  EXPECT_NEAR(dy(0), (1 - 1.5 * t * t) / 2, 1e-12);
  EXPECT_NEAR(dy(1), t, 1e-12);
  EXPECT_NEAR(d2y(0), -1.5 * t, 1e-12);
  EXPECT_NEAR(d2y(1), 1, 1e-12);
}

TEST(Der, NestedOrdersOfAPath) {
  // r = [cos t; sin t; t^2]: der(der(r)) = [-cos t; -sin t; 2]; der(r, 3) = [sin t; -cos t; 0]
  const std::string text = "r = [cos(t); sin(t); t^2]\nlog der(der(r)) as a, der(r, 3) as j\n";
  const double t = 1.1;
  EXPECT_LT((evaluate_logged(text, "a", t) - (Matrix(3, 1) << -std::cos(t), -std::sin(t), 2).finished()).norm(), 1e-15);
  EXPECT_LT((evaluate_logged(text, "j", t) - (Matrix(3, 1) << std::sin(t), -std::cos(t), 0).finished()).norm(), 1e-15);
}

TEST(Der, FourthOrderThroughElementwiseFunctions) {
  const double t = 0.9;
  EXPECT_NEAR(evaluate_logged("y = der(sin(2*t), 4)\nlog y\n", "y", t)(0), 16 * std::sin(2 * t), 1e-13);
  EXPECT_NEAR(evaluate_logged("y = der(log(t), 4)\nlog y\n", "y", t)(0), -6 / std::pow(t, 4), 1e-12);
  EXPECT_NEAR(evaluate_logged("y = der(sqrt(t), 3)\nlog y\n", "y", t)(0), 3.0 / 8 * std::pow(t, -2.5), 1e-13);
  // exp(t^2): the third derivative (8 t^3 + 12 t) exp(t^2) needs the inner second and third derivatives
  EXPECT_NEAR(evaluate_logged("y = der(exp(t^2), 3)\nlog y\n", "y", t)(0), (8 * t * t * t + 12 * t) * std::exp(t * t), 1e-12);
}

TEST(Der, CheckShowsWhatDerExpandedTo) {
  auto file = write_file(scratch_directory("der-check") / "d.tdl", "A = [sin(3*t), t]\nB = der(A)*2\n");
  auto r = run_cli("check " + file);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("der(A)"));
  EXPECT_THAT(r.out, HasSubstr("concat d1"));
  EXPECT_THAT(r.out, HasSubstr("der(sin(3*t))"));
  EXPECT_THAT(r.out, HasSubstr("from der"));
}

TEST(Der, CheckCountsTheMinorStepAndTheTimeOnlyNodesOfFigure2) {
  // 22 nodes: t, 3*t, sin, cos, -cos, A and their 6 derivatives, with_dM*der(M) (13 on t alone),
  // then X, der(M)*X, M*X, E, S(E), the sum (gain is its weight of S(E)) and the solve; J and
  // X_true only for the log.
  auto r = run_cli("check " + source_path("diagrams/inverse_terminal.tdl"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("22 nodes (6 from der), 20 of them for dx/dt (13 on t alone)"));
}

TEST(Der, NoFiniteDifferencesTheDerivativeIsExactEvenWithHugeSteps) {
  // With a step of 1, a difference quotient would be far off; der() is exact at every logged point.
  auto r = run_text("y = sin(5*t)\nlog y, der(y)\nsimulate stop = 4, solver = ode1, step = 1\n");
  for (Index i = 0; i < r.log.channels[1].samples(); ++i)
    EXPECT_NEAR(r.log.find("der(y)")->values[i], 5 * std::cos(5 * r.log.times[i]), 1e-14);
}

}  // namespace
