// The error monitor: measured settling time against a known crossing, and the
// prediction of eq. (18) from the actual initial error.
#include "blocks/settling_time.hpp"
#include "tests/support/diagram_helpers.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace terminus;
using namespace terminus::testing;

namespace {

std::map<std::string, double> monitor_statistics(const RunResult& r, const std::string& name) {
  return block_statistics(*r.compiled, name);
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

TEST(ErrorMonitor, PredictsEq18FromTheLargestInitialError) {
  auto r = run_text("E = [-1, 0.2; 0, -0.5] + 0*t\nJ = error_monitor(E, activation = \"terminal\", gain = 5, delta = 0.5)\nlog J\n"
                    "simulate stop = 0.1, solver = ode1, step = 0.01\n");
  auto stats = monitor_statistics(r, "J");
  EXPECT_DOUBLE_EQ(stats["initial_max_abs"], 1.0);
  EXPECT_DOUBLE_EQ(stats["predicted_settling_time"], terminal_settling_time(5, 0.5, 1.0));
  EXPECT_TRUE(std::isnan(stats["measured_settling_time"]));  // never settled
}

}  // namespace
