// Zero crossings: located switches against closed-form event times.
#include "core/zero_crossing_location.hpp"
#include "tests/support/derivative_samples.hpp"
#include "tests/support/diagram_helpers.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

using namespace terminus;
using namespace terminus::testing;
using ::testing::HasSubstr;

namespace {

Matrix channel_last(const RunResult& r, const std::string& name) {
  const LogChannel& c = *r.log.find(name);
  return c.sample(c.samples() - 1);
}

TERMINUS_DERIVATIVE_SAMPLES(
    {"saturate", "y = saturate(U, lower = 0.5, upper = 2)"},
    {"compare", "y = compare(U, 1, op = \">=\") + 0*U"},
    {"switch", "y = switch(U, s, V)"},
    {"relay", "y = relay(U, on_point = 1, off_point = 0) + 0*U"},
    {"hit_crossing", "y = hit_crossing(s) + 0*s"},
    {"stop_when", "y = stop_when(0*s) + 0*s"});

// The Illinois bracket alone, on g = sin(t) - 0.5 and t^3 - 2 (first crossing wins).
TEST(ZeroCrossingLocation, BracketsTheFirstCrossingToTheTolerance) {
  auto g = [](double t, Vector& out) {
    out.resize(2);
    out << std::sin(t) - 0.5, t * t * t - 2;
  };
  Vector g0, g1;
  g(0, g0);
  g(2, g1);
  const LocatedCrossing c = locate_crossing(0, g0, 2, g1, {0, 0}, 1e-14, g);
  EXPECT_EQ(c.function, 0);
  EXPECT_LE(c.right - c.left, 1e-14);
  EXPECT_NEAR(c.right, std::asin(0.5), 1e-14);
  EXPECT_LT(c.evaluations, 20);
  // only a falling crossing counts: sin(t) - 0.5 rises there, t^3 - 2 is then the first
  EXPECT_FALSE(crossed(-1, 1, -1));
  const LocatedCrossing rising = locate_crossing(0, g0, 2, g1, {-1, 1}, 1e-14, g);
  EXPECT_EQ(rising.function, 1);
  EXPECT_NEAR(rising.right, std::cbrt(2.0), 1e-13);
}

// h'' = -g from 10 m, v reset to -0.8 v where h falls through 0: the n-th bounce at
// t1 + sum_{k<n} 2 e^k v1 / g, t1 = sqrt(2 h0 / g), v1 = g t1.
TEST(ZeroCrossings, ABouncingBallBouncesAtTheClosedFormTimes) {
  auto r = run_text(
      "h = integrator(v, initial = 10)\n"
      "v = integrator(-9.81 + 0*t, h, -0.8*v, initial = 0, reset = \"falling\", initial_source = \"external\")\n"
      "log h, v\nsimulate stop = 12, solver = ode45, rtol = 1e-10, atol = 1e-12\n");
  ASSERT_EQ(r.summary.status, RunStatus::completed) << r.summary.message;
  const double g = 9.81, e = 0.8, t1 = std::sqrt(2 * 10 / g), v1 = g * t1;
  std::vector<double> expected{t1};
  while (expected.size() < 12) expected.push_back(expected.back() + 2 * std::pow(e, static_cast<double>(expected.size())) * v1 / g);
  const auto &h = r.log.find("h")->values, &v = r.log.find("v")->values;
  std::vector<double> bounces;  // logged at each: h = 0 and the rebound speed
  for (size_t i = 0; i < h.size(); ++i)
    if (std::abs(h[i]) < 1e-9 && v[i] > 0) bounces.push_back(r.log.times[i]);
  ASSERT_EQ(bounces.size(), expected.size());
  for (size_t n = 0; n < bounces.size(); ++n) EXPECT_NEAR(bounces[n], expected[n], 1e-9) << "bounce " << n + 1;
  EXPECT_EQ(r.summary.zero_crossings_located, 12);
  EXPECT_EQ(block_statistics(*r.compiled, "v").at("resets"), 12);
}

// x' = s - x with s a relay on at x = 1 (s = -2) and off at x = -1 (s = 2), from x = 0: the
// relay switches at ln 2, then every ln 3.
TEST(ZeroCrossings, ARelaySwitchesAtTheAnalyticTimes) {
  auto r = run_text(
      "x = integrator(s - x, initial = 0)\n"
      "s = relay(x, on_point = 1, off_point = -1, on_value = -2, off_value = 2)\n"
      "log s\nsimulate stop = 10, solver = ode45, rtol = 1e-12, atol = 1e-12\n");
  ASSERT_EQ(r.summary.status, RunStatus::completed) << r.summary.message;
  const auto& s = r.log.find("s")->values;
  std::vector<double> switches;
  for (size_t i = 1; i < s.size(); ++i)
    if (s[i] != s[i - 1]) switches.push_back(r.log.times[i]);
  ASSERT_EQ(switches.size(), 9u);  // ln 2 + 8 ln 3 = 9.48 < 10
  for (size_t n = 0; n < switches.size(); ++n)
    EXPECT_NEAR(switches[n], std::log(2.0) + static_cast<double>(n) * std::log(3.0), 1e-9) << "switch " << n + 1;
  EXPECT_EQ(block_statistics(*r.compiled, "s").at("switches"), 9);
}

TEST(ZeroCrossings, FixedStepSolversAndZeroCrossingsOffSwitchInsideSteps) {
  const std::string relay = "x = integrator(s - x, initial = 0)\ns = relay(x, on_point = 1, off_point = -1, on_value = -2, off_value = 2)\nlog s\n";
  auto fixed = run_text(relay + "simulate stop = 10, solver = ode4, step = 0.01\n");
  EXPECT_EQ(fixed.summary.zero_crossings_located, 0);
  EXPECT_EQ(fixed.summary.zero_crossings_stepped_over, 9);
  auto off = run_text(relay + "simulate stop = 10, solver = ode45, zero_crossings = off\n");
  EXPECT_EQ(off.summary.zero_crossings_located, 0);
  // each switch late by up to a step, and the steps of ode45 long: fewer switches in the run
  EXPECT_EQ(off.summary.zero_crossings_stepped_over, block_statistics(*off.compiled, "s").at("switches"));
  EXPECT_GE(off.summary.zero_crossings_stepped_over, 5);
  // a switch inside a step is late by up to a step: the first, at ln 2, no better than 0.01
  const auto& s = fixed.log.find("s")->values;
  size_t first = 1;
  while (s[first] == s[first - 1]) ++first;
  EXPECT_GT(fixed.log.times[first] - std::log(2.0), 1e-4);
  EXPECT_LT(fixed.log.times[first] - std::log(2.0), 0.0101);
}

TEST(ZeroCrossings, SignAndAbsSwitchExactlyWhereTheirInputCrossesZero) {
  // x' = 2 - sign(x - 0.5): 3 below 0.5, 1 above; x = 3t to t = 1/6, then 0.5 + (t - 1/6)
  auto r = run_text("x = integrator(2 - sign(x - 0.5), initial = 0)\ny = integrator(abs(t - 1), initial = 0)\nlog x, y\n"
                    "simulate stop = 2, solver = ode45, rtol = 1e-10, atol = 1e-12\n");
  ASSERT_EQ(r.summary.status, RunStatus::completed) << r.summary.message;
  EXPECT_NEAR(r.log.find("x")->values.back(), 0.5 + (2 - 1.0 / 6), 1e-9);
  EXPECT_NEAR(r.log.find("y")->values.back(), 1.0, 1e-9);  // the integral of |t - 1| over [0, 2]
  EXPECT_EQ(r.summary.zero_crossings_located, 2);
}

TEST(ZeroCrossings, StopWhenEndsTheRunAtTheLocatedCrossing) {
  // A ball thrown up at 10 m/s from 0: stop where it falls back through 0, at 2 v0 / g.
  auto r = run_text("h = integrator(v, initial = 0)\nv = integrator(-9.81 + 0*t, initial = 10)\n"
                    "s = stop_when(h < 0)\nlog h\nsimulate stop = 10, solver = ode45, rtol = 1e-10\n");
  EXPECT_EQ(r.summary.status, RunStatus::completed);
  EXPECT_NEAR(r.summary.end_time, 2 * 10 / 9.81, 1e-9);
  EXPECT_THAT(r.summary.stopped_by, HasSubstr("stop_when 's'"));
  EXPECT_THAT(r.summary.message, HasSubstr("stopped at t = 2.0387"));
}

TEST(ZeroCrossings, ComparisonsAreOperatorsThatSwitchAtTheLocatedCrossing) {
  // 1:3 < 2 is (1:3) < 2, as in MATLAB; t >= 1 switches at t = 1 exactly, t ~= 0 right after the start
  auto r = run_text("b = 1:3 < 2\nc = (t >= 1) + 2*(t ~= 0) + 4*(t == 0)\nx = integrator(t > 0.5, initial = 0)\nlog b, c, x\n"
                    "simulate stop = 2, solver = ode45\n");
  ASSERT_EQ(r.summary.status, RunStatus::completed) << r.summary.message;
  EXPECT_EQ(channel_last(r, "b"), (Matrix(1, 3) << 1, 0, 0).finished());
  const auto& c = r.log.find("c")->values;
  for (size_t k = 0; k < c.size(); ++k) {
    const double t = r.log.times[k];
    EXPECT_EQ(c[k], (t >= 1 ? 1 : 0) + (t != 0 ? 2 : 0) + (t == 0 ? 4 : 0)) << t;
  }
  EXPECT_NEAR(r.log.find("x")->values.back(), 1.5, 1e-12);  // the integral of the step at 0.5
  EXPECT_THAT(compile_error("x = 1 ~ 2\nlog x\n"), HasSubstr("test.tdl:1:7: error: unexpected character '~'"));
}

TEST(ZeroCrossings, HitCrossingMakesTheSolverStepOntoTheCrossing) {
  auto r = run_text("y = hit_crossing(sin(t) - 0.5, direction = \"rising\")\nlog y\nsimulate stop = 10, solver = ode45\n");
  std::vector<double> hits;
  for (size_t i = 0; i < r.log.times.size(); ++i)
    if (r.log.find("y")->values[i] == 1) hits.push_back(r.log.times[i]);
  ASSERT_EQ(hits.size(), 2u);  // pi/6 and pi/6 + 2 pi
  EXPECT_NEAR(hits[0], M_PI / 6, 1e-12);
  EXPECT_NEAR(hits[1], M_PI / 6 + 2 * M_PI, 1e-12);
}

TEST(ZeroCrossings, ChatteringAboutZeroIsAClearError) {
  // x' = -sign(x): x reaches 0 at t = 1 and would switch on every step after it
  auto r = run_text("x = integrator(-sign(x), initial = 1)\nlog x\nsimulate stop = 3, solver = ode45\n");
  EXPECT_EQ(r.summary.status, RunStatus::failed);
  EXPECT_THAT(r.summary.message, HasSubstr("chatters about 0"));
  EXPECT_THAT(r.summary.message, HasSubstr("zero_crossings = off"));
  EXPECT_NEAR(r.summary.end_time, 1.0, 1e-6);
  auto off = run_text("x = integrator(-sign(x), initial = 1)\nlog x\nsimulate stop = 3, solver = ode45, zero_crossings = off\n");
  EXPECT_EQ(off.summary.status, RunStatus::completed) << off.summary.message;
  EXPECT_LT(std::abs(off.log.find("x")->values.back()), 1e-2);
}

}  // namespace

namespace {

// x' = cos t held within [-1.2, 0.5]: sin t to pi/6, 0.5 to pi/2, sin t - 0.5 to pi + asin 0.7,
// -1.2 to 3 pi/2, then sin t - 0.2. Each limit is entered and left at a located crossing.
TEST(ZeroCrossings, AnIntegratorsLimitsAreEnteredAndLeftAtTheLocatedCrossings) {
  auto exact = [](double t) {
    if (t < M_PI / 6) return std::sin(t);
    if (t < M_PI / 2) return 0.5;
    if (t < M_PI + std::asin(0.7)) return std::sin(t) - 0.5;
    if (t < 1.5 * M_PI) return -1.2;
    return std::sin(t) - 0.2;
  };
  auto r = run_text("x = integrator(cos(t), initial = 0, upper = 0.5, lower = -1.2)\nlog x\n"
                    "simulate stop = 6, solver = ode45, rtol = 1e-10, atol = 1e-12\n");
  ASSERT_EQ(r.summary.status, RunStatus::completed) << r.summary.message;
  double worst = 0;
  for (size_t k = 0; k < r.log.times.size(); ++k) worst = std::max(worst, std::abs(r.log.find("x")->values[k] - exact(r.log.times[k])));
  EXPECT_LT(worst, 1e-8);
  EXPECT_GE(r.summary.zero_crossings_located, 4);
  // the four switches are steps' ends
  for (double t : {M_PI / 6, M_PI / 2, M_PI + std::asin(0.7), 1.5 * M_PI}) {
    double nearest = 1;
    for (double logged : r.log.times) nearest = std::min(nearest, std::abs(logged - t));
    EXPECT_LT(nearest, 1e-8) << "a step ends at " << t;  // as exact as the state there, 2e-9
  }
}

}  // namespace

namespace {

// x' = step(t - 1.2345) - x from 0: x(3) = 1 - exp(-(3 - 1.2345)); located, the jump costs ode45
// no string of rejected steps.
TEST(ZeroCrossings, AStepsJumpIsSteppedOnto) {
  const std::string text = "x = integrator(step(time = 1.2345) - x, initial = 0)\nlog x\nsimulate stop = 3, solver = ode45, rtol = 1e-10, atol = 1e-12";
  auto located = run_text(text + "\n"), off = run_text(text + ", zero_crossings = off\n");
  const double exact = 1 - std::exp(-(3 - 1.2345));
  EXPECT_NEAR(located.log.find("x")->values.back(), exact, 1e-9);
  EXPECT_EQ(located.summary.zero_crossings_located, 1);
  EXPECT_LT(located.summary.stats.rejected_steps, off.summary.stats.rejected_steps / 4);
  bool on_the_jump = false;
  for (double t : located.log.times) on_the_jump = on_the_jump || std::abs(t - 1.2345) < 1e-12;
  EXPECT_TRUE(on_the_jump);
}

}  // namespace
