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
    {"error_monitor", "y = error_monitor(V - U)"},
    {"settling_times", "y = settling_times(V - U)", false, true});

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

// An error held at E(0): the prediction alone, from the actual E(0).
std::map<std::string, double> prediction(const std::string& error, const std::string& activation, const std::string& monitor) {
  auto r = run_text("E = " + error + " + 0*t\nS = " + activation + "\nJ = error_monitor(E, S, " + monitor + ")\nlog J\n"
                    "simulate stop = 0.1, solver = ode1, step = 0.01\n");
  return monitor_statistics(r, "J");
}

TEST(ErrorMonitor, PredictsEq18AndTheTimeToTheToleranceFromTheLargestInitialError) {
  auto stats = prediction("[-1, 0.2; 0, -0.5]", "terminal(E, delta = 0.3)", "gain = 5, norm = \"max\"");
  EXPECT_DOUBLE_EQ(stats["initial_max_abs"], 1.0);
  EXPECT_NEAR(stats["time_to_zero"], terminal_settling_time(5, 0.3, 1.0), 1e-12);
  // From |e| = 1e-6 to 0 under de/dt = -5 S(e), S(e) ~ sqrt(0.3 e): 2 sqrt(1e-6 / 0.3) / 5, to first order.
  EXPECT_NEAR(stats["predicted_settling_time"], terminal_settling_time(5, 0.3, 1.0) - 2 * std::sqrt(1e-6 / 0.3) / 5, 1e-9);
  EXPECT_TRUE(std::isnan(stats["measured_settling_time"]));  // never settled
}

// Each activation answers for itself through its S: the monitor names none of them.
TEST(ErrorMonitor, PredictionComesFromWhicheverActivationDrivesS) {
  auto predicted = [&](const std::string& activation, const std::string& norm, const char* which = "predicted_settling_time") {
    auto stats = prediction("[0.8; -0.3]", activation, "gain = 4, tolerance = 1e-3, norm = \"" + norm + "\"");
    return stats.count(which) ? stats[which] : std::nan("");
  };
  EXPECT_NEAR(predicted("power_activation(E, p = 0.25)", "max", "time_to_zero"), power_settling_time(4, 0.25, 0.8), 1e-12);
  EXPECT_NEAR(predicted("tunable(E, r = 0.5, k1 = 2, k2 = 3)", "max", "time_to_zero"), tunable_settling_time(4, 0.5, 2, 3, 0.8), 1e-12);
  // |e|^p from 0.8 to 1e-3: (0.8^(1-p) - 1e-3^(1-p)) / (4 (1-p))
  EXPECT_NEAR(predicted("power_activation(E, p = 0.25)", "max"), (std::pow(0.8, 0.75) - std::pow(1e-3, 0.75)) / 3, 1e-12);
  // In the Frobenius norm the two elements (0.8, 0.3) are below 1e-3 once the larger is below 1e-3/sqrt(2): a bound.
  EXPECT_NEAR(predicted("power_activation(E, p = 0.25)", "fro"), (std::pow(0.8, 0.75) - std::pow(1e-3 / std::sqrt(2), 0.75)) / 3, 1e-12);
  // S(e) = e scales: |E(t)|_F = |E(0)|_F exp(-4 t) reaches 1e-3 at ln(|E(0)|_F / 1e-3) / 4, exactly.
  EXPECT_NEAR(predicted("linear(E)", "fro"), std::log(std::hypot(0.8, 0.3) / 1e-3) / 4, 1e-12);
  EXPECT_NEAR(predicted("linear(E)", "max"), std::log(0.8 / 1e-3) / 4, 1e-12);
  EXPECT_TRUE(std::isnan(predicted("linear(E)", "max", "time_to_zero")));  // asymptotic: never 0
  // An activation without a closed form still gets one: S = tanh-shaped, asymptotic near 0.
  EXPECT_GT(predicted("bipolar_sigmoid(E)", "max"), std::log(0.8 / 1e-3) / (4 * 4 / 2 * (1 + std::exp(-4.0)) / (1 - std::exp(-4.0))));
}

TEST(ErrorMonitor, TheLargestElementNormIsSelectable) {
  BlockHarness h("error_monitor", {{"norm", std::string("max")}});
  const Matrix e = (Matrix(2, 2) << 3, 0, 0, -4).finished(), de = (Matrix(2, 2) << 1, 7, -2, 0.5).finished();
  h.input("E", e, {de});
  EXPECT_DOUBLE_EQ(h.output()(0), 4.0);
  EXPECT_DOUBLE_EQ(h.output("y", 1)(0), -0.5);  // d|e_22|/dt = sgn(-4) * 0.5
}

// 10^4 elements at 1e-3 exp(-10 t): every one is below 1e-4 from t = ln(10)/10, their Frobenius
// norm only from ln(1000)/10 = 0.69 s, after the run.
TEST(ErrorMonitor, InTheLargestElementNormManySmallElementsSettle) {
  const std::string e = "E = 1e-3*exp(-10*t)*ones(100, 100)\n";
  auto fro = run_text(e + "J = error_monitor(E, tolerance = 1e-4)\nlog J\nsimulate stop = 0.5, solver = ode4, step = 0.01\n");
  auto max = run_text(e + "J = error_monitor(E, tolerance = 1e-4, norm = \"max\")\nlog J\nsimulate stop = 0.5, solver = ode4, step = 0.01\n");
  EXPECT_TRUE(std::isnan(monitor_statistics(fro, "J")["measured_settling_time"]));
  EXPECT_NEAR(monitor_statistics(max, "J")["measured_settling_time"], std::log(10.0) / 10, 1e-6);
}

// A crossing in the run's last 5% is not settling: whether |E| stays below is not seen.
TEST(ErrorMonitor, ACrossingNearTheEndOfTheRunIsNotSettling) {
  // |E| = exp(-t) reaches 1e-2 at ln(100) = 4.605 s
  auto late = run_text("E = exp(-t)\nJ = error_monitor(E, tolerance = 1e-2)\nlog J\nsimulate stop = 4.7, solver = ode4, step = 0.001\n");
  auto stats = monitor_statistics(late, "J");
  EXPECT_TRUE(std::isnan(stats["measured_settling_time"]));
  EXPECT_NEAR(stats["below_since"], std::log(100.0), 1e-6);
  auto early = run_text("E = exp(-t)\nJ = error_monitor(E, tolerance = 1e-2)\nlog J\nsimulate stop = 5, solver = ode4, step = 0.001\n");
  EXPECT_NEAR(monitor_statistics(early, "J")["measured_settling_time"], std::log(100.0), 1e-6);
}

// Each element's own crossing, at every logged point and in the final value.
TEST(SettlingTimes, EachElementSettlesWhenItsMagnitudeStaysBelowTheTolerance) {
  auto r = run_text("E = [exp(-t); 2*exp(-2*t); exp(-t) + step(time = 3, before = 0, after = 1)]\n"
                    "T = settling_times(E, tolerance = 1e-1)\nlog T\nsimulate stop = 6, solver = ode4, step = 0.001\n");
  const LogChannel& t = *r.log.find("T");
  const Matrix last = t.sample(t.samples() - 1);
  EXPECT_NEAR(last(0), std::log(10.0), 1e-6);
  EXPECT_NEAR(last(1), std::log(20.0) / 2, 1e-6);
  EXPECT_TRUE(std::isnan(last(2)));  // above 1 after t = 3
  EXPECT_TRUE(std::isnan(t.sample(1000)(0)));  // at t = 1 no element is below yet
}

TEST(ErrorMonitor, WithAGainItsSecondInputMustBeAnActivation) {
  EXPECT_THAT(compile_error("E = [1; 2] + 0*t\nJ = error_monitor(E, 2*E, gain = 5)\n"),
              HasSubstr("input S must be the output of an activation block"));
  EXPECT_THAT(compile_error("E = [1; 2] + 0*t\nJ = error_monitor(E, der(terminal(E)), gain = 5)\n"),
              HasSubstr("input S must be the output of an activation block"));
  EXPECT_THAT(compile_error("E = [1; 2] + 0*t\nJ = error_monitor(E, gain = 5)\n"), HasSubstr("2 inputs"));
}

}  // namespace
