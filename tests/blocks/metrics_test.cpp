// The error monitor: measured settling time against a known crossing, and the
// prediction of eq. (18) from the actual initial error.
#include "blocks/settling_time.hpp"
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
    {"error_monitor", "y = error_monitor(V - U)"});

std::map<std::string, double> monitor_statistics(const RunResult& r, const std::string& name) {
  return block_statistics(*r.compiled, name);
}

// error_monitor alone: y = |E|_F, der(y) = <E, dE> / |E|.
TEST(ErrorMonitor, AloneIsTheNormAndItsDerivative) {
  BlockHarness h("error_monitor");
  const Matrix e = (Matrix(2, 2) << 3, 0, 0, -4).finished(), de = (Matrix(2, 2) << 1, 7, -2, 0.5).finished();
  h.input("E", e, {de});
  EXPECT_DOUBLE_EQ(h.output()(0), 5.0);
  EXPECT_DOUBLE_EQ(h.output("y", 1)(0), (3 * 1 + -4 * 0.5) / 5.0);
}

TEST(ErrorMonitor, MeasuresTheFirstTimeAfterWhichTheNormStaysBelowTheTolerance) {
  // |E| = e^{-2t} * sqrt(2): below 1e-3 from t = ln(sqrt(2) * 1e3) / 2
  auto r = run_text("E = [1; 1]*exp(-2*t)\nJ = error_monitor(E, tolerance = 1e-3)\nlog J\nsimulate stop = 6, solver = ode4, step = 0.01\n");
  EXPECT_NEAR(monitor_statistics(r, "J")["measured_settling_time"], std::log(std::sqrt(2.0) * 1e3) / 2, 1e-6);
  EXPECT_NEAR(r.log.find("J")->values[100], std::sqrt(2.0) * std::exp(-2.0), 1e-12);
}

TEST(ErrorMonitor, ARiseAboveTheToleranceRestartsTheClock) {
  auto r = run_text("E = exp(-3*t) + step(time = 2, before = 0, after = 1)*exp(-3*(t - 2))\nJ = error_monitor(E, tolerance = 1e-2)\n"
                    "log J\nsimulate stop = 6, solver = ode4, step = 0.01\n");
  EXPECT_NEAR(monitor_statistics(r, "J")["measured_settling_time"], 2 + std::log(100.0) / 3, 1e-3);
}

TEST(ErrorMonitor, AsksTheActivationForEq18FromTheLargestInitialError) {
  auto r = run_text("E = [-1, 0.2; 0, -0.5] + 0*t\nS = terminal(E, delta = 0.3)\nJ = error_monitor(E, S, gain = 5)\nlog J\n"
                    "simulate stop = 0.1, solver = ode1, step = 0.01\n");
  auto stats = monitor_statistics(r, "J");
  EXPECT_DOUBLE_EQ(stats["initial_max_abs"], 1.0);
  EXPECT_DOUBLE_EQ(stats["predicted_settling_time"], terminal_settling_time(5, 0.3, 1.0));
  EXPECT_TRUE(std::isnan(stats["measured_settling_time"]));  // never settled
}

// Each activation with a settling law answers for itself: the monitor names none of them.
TEST(ErrorMonitor, PredictionComesFromWhicheverActivationDrivesS) {
  const std::string e = "E = [0.8; -0.3] + 0*t\n";
  auto predicted = [&](const std::string& activation) {
    auto r = run_text(e + "S = " + activation + "\nJ = error_monitor(E, S, gain = 4, tolerance = 1e-3)\nlog J\n"
                          "simulate stop = 0.01, solver = ode1, step = 0.01\n");
    auto stats = monitor_statistics(r, "J");
    return stats.count("predicted_settling_time") ? stats["predicted_settling_time"] : std::nan("");
  };
  EXPECT_DOUBLE_EQ(predicted("power_activation(E, p = 0.25)"), power_settling_time(4, 0.25, 0.8));
  EXPECT_DOUBLE_EQ(predicted("sign_bi_power(E, r = 0.4)"), sign_bi_power_settling_bound(4, 0.4, 0.8));
  EXPECT_DOUBLE_EQ(predicted("tunable(E, r = 0.5, k1 = 2, k2 = 3)"), tunable_settling_time(4, 0.5, 2, 3, 0.8));
  // S(e) = e: |E(t)| = |E(0)| exp(-4 t) reaches 1e-3 at ln(|E(0)| / 1e-3) / 4
  EXPECT_NEAR(predicted("linear(E)"), std::log(std::hypot(0.8, 0.3) / 1e-3) / 4, 1e-14);
  EXPECT_NEAR(predicted("power_activation(E, p = 1)"), std::log(std::hypot(0.8, 0.3) / 1e-3) / 4, 1e-14);
  EXPECT_TRUE(std::isnan(predicted("bipolar_sigmoid(E)")));  // no closed form: not reported
}

TEST(ErrorMonitor, WithAGainItsSecondInputMustBeAnActivation) {
  EXPECT_THAT(compile_error("E = [1; 2] + 0*t\nJ = error_monitor(E, 2*E, gain = 5)\n"),
              HasSubstr("input S must be the output of an activation block"));
  EXPECT_THAT(compile_error("E = [1; 2] + 0*t\nJ = error_monitor(E, der(terminal(E)), gain = 5)\n"),
              HasSubstr("input S must be the output of an activation block"));
  EXPECT_THAT(compile_error("E = [1; 2] + 0*t\nJ = error_monitor(E, gain = 5)\n"), HasSubstr("2 inputs"));
}

}  // namespace
