// The networks of examples/znn, each written with its error function alone (znn_design):
// the solution against its closed form (or, for the QP, the KKT system solved directly), and
// the measured settling time against the quadrature of the activation's S.
#include "tests/support/diagram_helpers.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace terminus;
using namespace terminus::testing;

namespace {

struct Example {
  const char* file;
  const char* solution;  // the network's state, logged
  const char* truth;     // its closed form
  double error;          // max |solution - truth| from settling + 0.1 s on, at most
};

class ZnnExample : public ::testing::TestWithParam<Example> {};

TEST_P(ZnnExample, MeetsItsClosedFormAndSettlesAsPredicted) {
  const Example& e = GetParam();
  RunResult r = run_file(source_path(std::string("examples/znn/") + e.file));
  ASSERT_EQ(r.summary.status, RunStatus::completed) << r.summary.message;
  auto monitor = block_statistics(*r.compiled, std::string(e.solution) + "/J");
  const double measured = monitor["measured_settling_time"], predicted = monitor["predicted_settling_time"];
  const LogChannel &x = *r.log.find(e.solution), &truth = *r.log.find(e.truth);
  double worst = 0;
  for (Index i = 0; i < x.samples(); ++i)
    if (r.log.times[static_cast<size_t>(i)] >= measured + 0.1) worst = std::max(worst, (x.sample(i) - truth.sample(i)).cwiseAbs().maxCoeff());
  std::printf("%s: settles at %.6f s, predicted %.6f s (%.2g%%); max |%s - %s| after it: %.3g\n", e.file, measured, predicted,
              100 * std::abs(measured - predicted) / predicted, e.solution, e.truth, worst);
  EXPECT_LT(std::abs(measured - predicted), 1e-3 * predicted);
  EXPECT_LT(worst, e.error);
}

INSTANTIATE_TEST_SUITE_P(Examples, ZnnExample,
                         ::testing::Values(Example{"sylvester.tdl", "X", "X_true", 1e-7}, Example{"lyapunov.tdl", "X", "X_true", 1e-7},
                                           Example{"square_root.tdl", "X", "X_true", 1e-7}, Example{"nonlinear.tdl", "x", "x_true", 1e-7},
                                           Example{"qp.tdl", "y", "y_true", 1e-7}, Example{"inverse.tdl", "X", "X_true", 1e-7}),
                         [](const auto& info) { return std::string(info.param.file).substr(0, std::string(info.param.file).find('.')); });

// n = 10^4: J sparse (M's tridiagonal pattern, 3 colours), solved by KLU; x logged by its error.
TEST(ZnnExampleSparse, TenThousandUnknownsMeetTheirClosedFormAndSettleAsPredicted) {
  RunResult r = run_file(source_path("examples/znn/sparse_system.tdl"));
  ASSERT_EQ(r.summary.status, RunStatus::completed) << r.summary.message;
  auto monitor = block_statistics(*r.compiled, "x/J");
  const double measured = monitor["measured_settling_time"], predicted = monitor["predicted_settling_time"];
  const LogChannel& error = *r.log.find("x_error");
  double worst = 0;
  for (Index i = 0; i < error.samples(); ++i)
    if (r.log.times[static_cast<size_t>(i)] >= measured + 0.1) worst = std::max(worst, error.sample(i)(0));
  const double colours = block_statistics(*r.compiled, "jacobian")["colours"];
  std::printf("n = 10^4: settles at %.6f s, predicted %.6f s; max |x - x_true| after it %.3g; J in %g coloured sweeps\n", measured,
              predicted, worst, colours);
  EXPECT_LT(std::abs(measured - predicted), 1e-3 * predicted);
  EXPECT_LT(worst, 1e-5);
  EXPECT_EQ(colours, 3);
}

// The library's equations on znn_design (diagrams/lib/znn.tdl), each against its closed form
// once every one has settled (the Lyapunov network, from the largest E(0), by 2.6 s).
TEST(ZnnLibrary, SylvesterLyapunovSquareRootAndQpMeetTheirClosedForms) {
  const std::string text = "use \"" + source_path("diagrams/lib/znn.tdl") + "\"\n"
      "A = [4 + sin(t), 1; 0.5, 3 + cos(t)]\n"
      "B = [-1, 0.5*sin(t); 0, -2]\n"
      "Xs = [sin(t), cos(t); 1, t/5]\n"
      "X1, E1, J1 = znn_sylvester(A, B, A*Xs - Xs*B, initial = zeros(2, 2))\n"
      "F = [-2 + 0.5*sin(t), 1; 0, -3]\n"
      "Ys = [2 + sin(t), 0.5*cos(t); 0.5*cos(t), 1.5]\n"
      "X2, E2, J2 = znn_lyapunov(F, -(F'*Ys + Ys*F), initial = zeros(2, 2))\n"
      "Zs = [2 + 0.5*sin(t), 0.3; 0.3, 1.5 + 0.2*cos(t)]\n"
      "X3, E3, J3 = znn_sqrt(Zs*Zs, initial = [2.3, 0.2; 0.4, 1.6])\n"
      "W = [3, 1; 1, 2]\n"
      "q = [sin(t); cos(t)]\n"
      "a = [1, 1 + 0.5*sin(t)]\n"
      "x, lambda, J4 = znn_qp(W, q, a, cos(t))\n"
      "y_true = [W, a'; a, 0] \\ [-q; cos(t)]\n"
      "y = [x; lambda]\n"
      "log X1, Xs, X2, Ys, X3, Zs, y, y_true\n"
      "simulate stop = 3.2, solver = ode4, step = 1e-4, log_step = 0.01\n";
  RunResult r = run_text(text);
  ASSERT_EQ(r.summary.status, RunStatus::completed) << r.summary.message;
  for (auto [solution, truth] : std::vector<std::pair<const char*, const char*>>{{"X1", "Xs"}, {"X2", "Ys"}, {"X3", "Zs"}, {"y", "y_true"}}) {
    const LogChannel &a = *r.log.find(solution), &b = *r.log.find(truth);
    double worst = 0;
    for (Index i = 0; i < a.samples(); ++i)
      if (r.log.times[static_cast<size_t>(i)] >= 2.8) worst = std::max(worst, (a.sample(i) - b.sample(i)).cwiseAbs().maxCoeff());
    std::printf("%s: max |%s - %s| from t = 2.8 on: %.3g\n", solution, solution, truth, worst);
    EXPECT_LT(worst, 1e-7) << solution;
  }
}

}  // namespace
