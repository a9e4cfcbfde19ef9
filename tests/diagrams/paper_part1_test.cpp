// Section 3 of the paper, from the diagram files themselves: the terminal and the
// asymptotic networks for the inverse and the pseudo-inverses follow their exact error
// trajectories, recover the exact (pseudo-)inverse after settling, and settle when
// eq. (18) says.
#include "blocks/settling_time.hpp"
#include "tests/support/diagram_helpers.hpp"
#include "tests/support/cli.hpp"
#include "tests/support/terminal_reference.hpp"

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <cmath>

using namespace terminus;
using namespace terminus::testing;

namespace {

struct PaperRun {
  RunResult run;
  std::map<std::string, double> monitor;  // the error monitor's statistics
};

PaperRun run_diagram(const std::string& name, std::vector<std::pair<std::string, std::string>> overrides = {}) {
  PaperRun r;
  r.run = run_file(source_path("diagrams/" + name), std::move(overrides));
  r.monitor = block_statistics(*r.run.compiled, "error_monitor");
  return r;
}

// max over the logged run of |J_E(t) - exact J_E(t)|, each element of E following the
// scalar design formula from its own logged initial value
double terminal_trajectory_error(const PaperRun& r, double kappa, double delta) {
  const LogChannel& e = *r.run.log.find("E");
  const LogChannel& j = *r.run.log.find("J_E");
  const Matrix e0 = e.sample(0);
  double worst = 0;
  for (Index i = 0; i < j.samples(); i += 7) {  // every 7th of 10^5 samples: the whole run, quickly
    const double t = r.run.log.times[i];
    double sum = 0;
    for (Index k = 0; k < e0.size(); ++k) sum += std::pow(terminal_error(e0(k), kappa, delta, t), 2);
    worst = std::max(worst, std::abs(j.values[i] - std::sqrt(sum)));
  }
  return worst;
}

double asymptotic_trajectory_error(const PaperRun& r, double rho) {
  const LogChannel& j = *r.run.log.find("J_E");
  double worst = 0;
  for (Index i = 0; i < j.samples(); ++i)
    worst = std::max(worst, std::abs(j.values[i] - j.values[0] * std::exp(-rho * r.run.log.times[i])));
  return worst;
}

// max |X - X_true| over the run from `from` on
double solution_error_after(const PaperRun& r, double from) {
  const LogChannel& x = *r.run.log.find("X");
  const LogChannel& truth = *r.run.log.find("X_true");
  double worst = 0;
  for (Index i = 0; i < x.samples(); ++i)
    if (r.run.log.times[i] >= from) worst = std::max(worst, (x.sample(i) - truth.sample(i)).cwiseAbs().maxCoeff());
  return worst;
}

class TerminalNetwork : public ::testing::TestWithParam<std::string> {};

TEST_P(TerminalNetwork, FollowsTheExactErrorTrajectoryAndSettlesAtEq18) {
  PaperRun r = run_diagram(GetParam());
  ASSERT_EQ(r.run.summary.status, RunStatus::completed) << r.run.summary.message;
  ASSERT_EQ(r.run.log.times.size(), 100001u);
  const double trajectory = terminal_trajectory_error(r, 5, 0.5);
  const double predicted = terminal_settling_time(5, 0.5, 1.0);
  const double measured = r.monitor["measured_settling_time"];
  const double solution = solution_error_after(r, predicted);
  std::printf("%s: max |J_E - exact| = %.3g, settling %.6f s (eq. (18): %.6f s, %.3f%%), max |X - X*| after t_s = %.3g\n",
              GetParam().c_str(), trajectory, measured, predicted, 100 * std::abs(measured - predicted) / predicted, solution);
  EXPECT_LT(trajectory, 1e-7);
  EXPECT_NEAR(r.monitor["time_to_zero"], 0.6098, 5e-5);
  // the time |E|_F takes to 1e-6, by quadrature of S: the measurement's own definition
  EXPECT_LT(std::abs(measured - r.monitor["predicted_settling_time"]), 1e-3 * r.monitor["predicted_settling_time"]);
  EXPECT_LT(std::abs(measured - predicted), 0.005 * predicted);
  EXPECT_LT(solution, 1e-7);
}

INSTANTIATE_TEST_SUITE_P(Paper, TerminalNetwork,
                         ::testing::Values("inverse_terminal.tdl", "left_inverse_terminal.tdl", "right_inverse_terminal.tdl"),
                         [](const auto& info) { return info.param.substr(0, info.param.find('.')); });

class AsymptoticNetwork : public ::testing::TestWithParam<std::string> {};

TEST_P(AsymptoticNetwork, FollowsTheExponentialForEveryRho) {
  for (int rho : {5, 8, 10}) {
    PaperRun r = run_diagram(GetParam(), {{"rho", std::to_string(rho)}});
    ASSERT_EQ(r.run.summary.status, RunStatus::completed) << r.run.summary.message;
    const double trajectory = asymptotic_trajectory_error(r, rho);
    std::printf("%s, rho = %d: max |J_E - J_E(0) e^-rho t| = %.3g\n", GetParam().c_str(), rho, trajectory);
    EXPECT_LT(trajectory, 1e-7) << "rho = " << rho;
    // not settled at the terminal network's settling time: J_E(t_s) = J_E(0) exp(-rho t_s)
    const Index at_ts = 6098;
    EXPECT_NEAR(r.run.log.find("J_E")->values[at_ts], r.run.log.find("J_E")->values[0] * std::exp(-rho * 0.6098), 1e-7);
    EXPECT_LT(solution_error_after(r, 5.0), 1e-7);
  }
}

INSTANTIATE_TEST_SUITE_P(Paper, AsymptoticNetwork,
                         ::testing::Values("inverse_asymptotic.tdl", "left_inverse_asymptotic.tdl", "right_inverse_asymptotic.tdl"),
                         [](const auto& info) { return info.param.substr(0, info.param.find('.')); });

struct Gains {
  double kappa, delta;
};

class OtherGains : public ::testing::TestWithParam<Gains> {};

TEST_P(OtherGains, SettlingTimeStillMatchesEq18) {
  const Gains g = GetParam();
  PaperRun r = run_diagram("inverse_terminal.tdl", {{"kappa", std::to_string(g.kappa)}, {"delta", std::to_string(g.delta)}});
  ASSERT_EQ(r.run.summary.status, RunStatus::completed) << r.run.summary.message;
  const double predicted = terminal_settling_time(g.kappa, g.delta, 1.0);
  const double measured = r.monitor["measured_settling_time"];
  std::printf("kappa = %g, delta = %g: settling %.6f s, eq. (18) %.6f s (%.3f%%), max |J_E - exact| = %.3g\n", g.kappa, g.delta, measured,
              predicted, 100 * std::abs(measured - predicted) / predicted, terminal_trajectory_error(r, g.kappa, g.delta));
  EXPECT_NEAR(r.monitor["time_to_zero"], predicted, 1e-11 * predicted);
  EXPECT_LT(std::abs(measured - predicted), 0.005 * predicted);
  EXPECT_LT(std::abs(measured - r.monitor["predicted_settling_time"]), 1e-3 * r.monitor["predicted_settling_time"]);
  EXPECT_LT(terminal_trajectory_error(r, g.kappa, g.delta), 1e-7);
}

INSTANTIATE_TEST_SUITE_P(Paper, OtherGains, ::testing::Values(Gains{8, 0.3}, Gains{3, 0.8}), [](const auto& info) {
  return "kappa" + std::to_string(static_cast<int>(info.param.kappa)) + "_delta" + std::to_string(static_cast<int>(info.param.delta * 10));
});

TEST(TerminalReference, MatchesTheClosedFormSettlingTime) {
  // the independent reference itself: e reaches 0 exactly at eq. (18)'s t_s
  const double ts = terminal_settling_time(5, 0.5, 1.0);
  EXPECT_GT(std::abs(terminal_error(-1, 5, 0.5, ts - 1e-3)), 0);
  EXPECT_EQ(terminal_error(-1, 5, 0.5, ts + 1e-9), 0);
  EXPECT_LT(terminal_error(-1, 5, 0.5, 0.3), 0);  // sign kept
  EXPECT_DOUBLE_EQ(terminal_error(-1, 5, 0.5, 0.0), -1.0);
}

}  // namespace

namespace {

TEST(PaperCli, JsonReportsMeasuredAndPredictedSettlingTime) {
  auto r = terminus::testing::run_cli("run " + source_path("diagrams/inverse_terminal.tdl") + " --json --stop 1");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["settling_times"].size(), 1u);
  const auto& s = j["settling_times"][0];
  const double measured = s["measured"], predicted = s["predicted"];
  EXPECT_NEAR(s["time_to_zero"].get<double>(), terminal_settling_time(5, 0.5, 1.0), 1e-11);  // eq. (18) from the actual |E(0)| = 1
  EXPECT_EQ(s["signal"], "J_E");
  EXPECT_DOUBLE_EQ(s["initial_max_abs"].get<double>(), 1.0);
  EXPECT_LT(std::abs(measured - predicted), 0.005 * predicted);
}

}  // namespace
