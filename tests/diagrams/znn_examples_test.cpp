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

}  // namespace
