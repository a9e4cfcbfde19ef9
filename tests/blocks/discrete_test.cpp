// The discrete blocks against closed forms, and the sample hits against k*period + offset.
#include "core/describe.hpp"
#include "tests/support/block_harness.hpp"
#include "tests/support/derivative_samples.hpp"
#include "tests/support/diagram_helpers.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

using namespace terminus;
using namespace terminus::testing;
using ::testing::HasSubstr;

namespace {

// Discrete blocks hold between hits: der(y) is 0 there (checked, with a Dirac refused, in
// derivative_rules_test.cpp); each sample's y changes at its hits.
TERMINUS_DERIVATIVE_SAMPLES(
    {.block = "unit_delay", .definition = "y = unit_delay(U, sample_time = 0.05)", .discrete = true},
    {.block = "zero_order_hold", .definition = "y = zero_order_hold(U, sample_time = 0.05)", .discrete = true},
    {.block = "rate_transition", .definition = "y = rate_transition(U, sample_time = 0.05)", .discrete = true},
    {.block = "memory", .definition = "y = memory(U, sample_time = 0.05)", .discrete = true},
    {.block = "discrete_integrator", .definition = "y = discrete_integrator(U, sample_time = 0.05)", .discrete = true},
    {.block = "discrete_state_space", .definition = "y = discrete_state_space(w, A = [0.5, 0.1; 0, 0.9], B = eye(2), C = eye(2), sample_time = 0.05)", .discrete = true},
    {.block = "discrete_transfer_fcn", .definition = "y = discrete_transfer_fcn(s, num = [1, 0.5], den = [1, -0.5], sample_time = 0.05)", .discrete = true},
    {.block = "band_limited_white_noise", .definition = "y = band_limited_white_noise(power = 1, rows = 2, sample_time = 0.05)", .discrete = true});

Matrix scalar(double v) { return Matrix::Constant(1, 1, v); }

TEST(UnitDelay, AloneOutputsItsStateAndTakesItsInputAtAnUpdate) {
  BlockHarness h("unit_delay", {{"initial", Matrix::Constant(2, 1, 7.0)}});
  h.sample_time(SampleTime::discrete(0.1)).input("u", (Matrix(2, 1) << 1, 2).finished());
  EXPECT_EQ(h.output(), Matrix::Constant(2, 1, 7.0));
  h.update();
  EXPECT_EQ(h.output(), (Matrix(2, 1) << 1, 2).finished());
}

TEST(DiscreteIntegrator, AloneStepsByGainTimesPeriodTimesInputAndResetsOnARisingEdge) {
  BlockHarness h("discrete_integrator", {{"gain", scalar(3)}, {"initial", scalar(1)}, {"reset", std::string("rising")}});
  h.sample_time(SampleTime::discrete(0.5)).input("u", scalar(2)).input("reset", scalar(-1));
  EXPECT_EQ(h.output()(0), 1);
  h.update();
  EXPECT_EQ(h.output()(0), 1 + 3 * 0.5 * 2);
  h.update().input("reset", scalar(1));  // the reset input rises before this hit
  EXPECT_EQ(h.output()(0), 1);
  h.update();
  EXPECT_EQ(h.output()(0), 1 + 3);
}

const std::vector<double>& channel(const RunResult& r, const std::string& name) { return r.log.find(name)->values; }

// Rows logged at hit k*period (a pure discrete diagram logs once per hit).
TEST(UnitDelay, AChainOfThreeDelaysTheSequenceByThreeSamples) {
  auto r = run_text(
      "u = zero_order_hold(t^2, sample_time = 0.1)\n"
      "a = unit_delay(u, initial = -1, sample_time = 0.1)\n"
      "b = unit_delay(a, initial = -2, sample_time = 0.1)\n"
      "c = unit_delay(b, initial = -3, sample_time = 0.1)\n"
      "log u, c\nsimulate stop = 2, solver = ode4, step = 0.1\n");
  ASSERT_EQ(r.summary.status, RunStatus::completed) << r.summary.message;
  const auto &t = r.log.times, &c = channel(r, "c");
  ASSERT_EQ(t.size(), 21u);
  for (size_t k = 0; k < t.size(); ++k) {
    EXPECT_EQ(t[k], 0.1 * static_cast<double>(k));
    // c[k] = u[k-3] = ((k-3) T)^2, and the initial values of the delays before it
    const double expected = k == 0 ? -3 : k == 1 ? -2 : k == 2 ? -1 : std::pow(0.1 * static_cast<double>(k - 3), 2);
    EXPECT_NEAR(c[k], expected, 1e-15) << "k = " << k;
  }
  EXPECT_EQ(r.summary.sample_hits, 21);
}

TEST(DiscreteStateSpace, MatchesItsClosedFormPowers) {
  // x[k+1] = A x[k] + B u with A = diag(0.5, -0.8) rotated, u = 1: x[k] = A^k x0 + (I - A^k)(I - A)^-1 B.
  auto r = run_text(
      "y = discrete_state_space(1, A = [0.5, 0.2; -0.1, 0.7], B = [1; 0.5], C = [1, 0; 0, 1], D = [0; 0], initial = [2; -1], "
      "sample_time = 0.01)\nlog y\nsimulate stop = 0.5, solver = ode1, step = 0.01\n");
  ASSERT_EQ(r.summary.status, RunStatus::completed) << r.summary.message;
  Matrix a(2, 2);
  a << 0.5, 0.2, -0.1, 0.7;
  Vector b(2), x0(2);
  b << 1, 0.5;
  x0 << 2, -1;
  const Matrix identity = Matrix::Identity(2, 2);
  const Vector fixed = (identity - a).inverse() * b;
  const auto& y = channel(r, "y");
  ASSERT_EQ(y.size(), 2u * 51);
  for (int k = 0; k <= 50; ++k) {
    Matrix ak = identity;
    for (int j = 0; j < k; ++j) ak = ak * a;
    const Vector expected = ak * x0 + (identity - ak) * fixed;
    EXPECT_NEAR(y[2 * k], expected(0), 1e-13) << k;
    EXPECT_NEAR(y[2 * k + 1], expected(1), 1e-13) << k;
  }
}

TEST(DiscreteTransferFcn, IsItsDifferenceEquation) {
  // H(z) = (z + 0.5)/(z - 0.5): y[k] = 0.5 y[k-1] + u[k] + 0.5 u[k-1], from rest, for u = 1.
  auto r = run_text("y = discrete_transfer_fcn(1, num = [1, 0.5], den = [1, -0.5], sample_time = 1)\nlog y\n"
                    "simulate stop = 20, solver = ode1, step = 1\n");
  const auto& y = channel(r, "y");
  double previous = 0, u_previous = 0;
  for (size_t k = 0; k < y.size(); ++k) {
    const double expected = 0.5 * previous + 1 + 0.5 * u_previous;
    EXPECT_NEAR(y[k], expected, 1e-14) << k;
    previous = expected;
    u_previous = 1;
  }
  EXPECT_NEAR(y.back(), 3.0, 1e-5);  // H(1) = 1.5 / 0.5
}

TEST(DiscreteIntegrator, ItsThreeMethodsSumARampAsTheirFormulasDo) {
  // u[k] = k T with T = 0.1, K = 2: forward y[k] = K T sum_{j<k} u[j]; backward includes u[k];
  // trapezoidal averages the two.
  auto r = run_text(
      "u = zero_order_hold(t, sample_time = 0.1)\n"
      "f = discrete_integrator(u, gain = 2, sample_time = 0.1)\n"
      "b = discrete_integrator(u, gain = 2, method = \"backward_euler\", sample_time = 0.1)\n"
      "z = discrete_integrator(u, gain = 2, method = \"trapezoidal\", sample_time = 0.1)\n"
      "l = discrete_integrator(u, gain = 2, upper = 0.5, sample_time = 0.1)\n"
      "log f, b, z, l\nsimulate stop = 1, solver = ode1, step = 0.1\n");
  for (int k = 0; k <= 10; ++k) {
    double before = 0;
    for (int j = 0; j < k; ++j) before += 0.1 * j;
    const double uk = 0.1 * k;
    EXPECT_NEAR(channel(r, "f")[k], 2 * 0.1 * before, 1e-14) << k;
    EXPECT_NEAR(channel(r, "b")[k], 2 * 0.1 * (before + uk), 1e-14) << k;
    EXPECT_NEAR(channel(r, "z")[k], 2 * 0.1 * (before + 0.5 * uk), 1e-14) << k;
    EXPECT_NEAR(channel(r, "l")[k], std::min(0.5, 2 * 0.1 * before), 1e-14) << k;
  }
}

TEST(DiscreteIntegrator, ResetsToItsInitialValueWhereTheResetInputRises) {
  auto r = run_text(
      "r = zero_order_hold(sin(2*pi*t), sample_time = 0.125)\n"
      "y = discrete_integrator(1, r, initial = 5, reset = \"rising\", sample_time = 0.125)\n"
      "log y, r\nsimulate stop = 2, solver = ode1, step = 0.125\n");
  // r rises from 0 at the first hits (0 to sin(pi/4)), and at t = 1.125 (sin(2 pi) is -2.4e-16):
  // the integrator counts T per hit from 5 and restarts at each hit where r rose.
  const auto &y = channel(r, "y"), &rr = channel(r, "r");
  double expected = 5;
  for (size_t k = 0; k < y.size(); ++k) {
    if (k > 0) {
      const bool rising = (rr[k - 1] < 0 && rr[k] >= 0) || (rr[k - 1] == 0 && rr[k] > 0);
      expected = rising ? 5 : expected + 0.125;
    }
    EXPECT_NEAR(y[k], expected, 1e-14) << k;
  }
  EXPECT_EQ(block_statistics(*r.compiled, "y").at("resets"), 2);
  EXPECT_EQ(y[9], 5);  // t = 1.125
}

TEST(BandLimitedWhiteNoise, HasThePowerOverTheSamplePeriodAsItsVarianceAndIsWhite) {
  auto r = run_text("n = band_limited_white_noise(power = 0.02, sample_time = 0.001, seed = 11)\nlog n\n"
                    "simulate stop = 100, solver = ode1, step = 0.001\n");
  const auto& n = channel(r, "n");
  const double count = static_cast<double>(n.size());
  double mean = 0, variance = 0, lag = 0;
  for (double v : n) mean += v / count;
  for (size_t k = 0; k < n.size(); ++k) {
    variance += (n[k] - mean) * (n[k] - mean) / count;
    if (k > 0) lag += (n[k] - mean) * (n[k - 1] - mean) / count;
  }
  const double expected = 0.02 / 0.001;  // power / T
  EXPECT_GT(count, 1e5);
  EXPECT_NEAR(variance / expected, 1.0, 0.02);      // 1e5 samples: the ratio's sd is 0.0045
  EXPECT_NEAR(mean / std::sqrt(expected), 0, 0.02);  // sd of the mean: 0.003
  EXPECT_NEAR(lag / variance, 0, 0.02);              // white: no correlation between hits
  auto again = run_text("n = band_limited_white_noise(power = 0.02, sample_time = 0.001, seed = 11)\nlog n\n"
                        "simulate stop = 1, solver = ode45\n");
  for (size_t k = 0; k < 1000; ++k) EXPECT_EQ(channel(again, "n")[k], n[k]) << "one seed, one sequence, whatever the solver";
}

// A discrete controller at 0.01 s sampling a continuous plant, and a second rate at 0.025 s
// with offset 0.005: every hit at exactly k*period + offset, for 10^6 periods.
TEST(SampleTimes, AMultiRateDiagramHitsExactlyAtKPeriodsPlusOffsetForAMillionPeriods) {
  auto r = run_text(
      "x = integrator(-x + u, initial = 1)\n"
      "u = zero_order_hold(-0.5*x, sample_time = 0.01)\n"
      "ts = zero_order_hold(t, sample_time = 0.01)\n"
      "k = unit_delay(k + 1, sample_time = 0.01)\n"
      "ts2 = zero_order_hold(t, sample_time = [0.025, 0.005])\n"
      "k2 = unit_delay(k2 + 1, sample_time = [0.025, 0.005])\n"
      "log ts, k, ts2, k2\nsimulate stop = 10000, solver = ode4, step = 0.01\n");
  ASSERT_EQ(r.summary.status, RunStatus::completed) << r.summary.message;
  const auto &ts = channel(r, "ts"), &k = channel(r, "k"), &ts2 = channel(r, "ts2"), &k2 = channel(r, "k2");
  const auto& times = r.log.times;
  long changes = 0, changes2 = 0;
  for (size_t i = 0; i < ts.size(); ++i) {
    // k and k2 count their rate's hits before the row's; the sample held is that of the last hit
    if (ts[i] != 0.01 * k[i] || ts2[i] != (times[i] < 0.005 ? 0.0 : 0.005 + 0.025 * k2[i])) {
      ADD_FAILURE() << "row " << i << " at t = " << times[i] << ": ts = " << ts[i] << " for k = " << k[i] << ", ts2 = " << ts2[i]
                    << " for k2 = " << k2[i];
      break;
    }
    changes += i > 0 && k[i] != k[i - 1];
    changes2 += i > 0 && k2[i] != k2[i - 1];
  }
  long last = 0, last2 = 0;  // the last hits at or before the stop time
  while (0.01 * static_cast<double>(last + 1) <= 10000) ++last;
  while (0.005 + 0.025 * static_cast<double>(last2 + 1) <= 10000) ++last2;
  EXPECT_GE(last, 999999);
  EXPECT_EQ(k.back(), static_cast<double>(last));
  EXPECT_EQ(changes, last);
  EXPECT_EQ(changes2, last2);
  std::vector<double> instants;  // where the two rates' hits coincide exactly, one instant
  for (long j = 0; j <= last; ++j) instants.push_back(0.01 * static_cast<double>(j));
  for (long j = 0; j <= last2; ++j) instants.push_back(0.005 + 0.025 * static_cast<double>(j));
  std::sort(instants.begin(), instants.end());
  EXPECT_EQ(r.summary.sample_hits, std::unique(instants.begin(), instants.end()) - instants.begin());
  EXPECT_EQ(r.log.times.back(), 10000);
}

// x' = -x + u, u = -x/2 held over each period T = 0.01: x[k+1] = x[k] (-0.5 + 1.5 exp(-T)), so
// x(1) = (-0.5 + 1.5 exp(-0.01))^100, whichever solver integrates between the hits.
TEST(SampleTimes, ADiscreteControllerOnAContinuousPlantIsItsClosedFormUnderEverySolverKind) {
  const double exact = std::pow(-0.5 + 1.5 * std::exp(-0.01), 100);
  for (const std::string settings : {"solver = ode45, rtol = 1e-10, atol = 1e-12", "solver = ode23, rtol = 1e-10, atol = 1e-12",
                                     "solver = radau5, rtol = 1e-10, atol = 1e-12", "solver = ode4, step = 0.001",
                                     "solver = ode4, step = 0.003"}) {
    auto r = run_text("x = integrator(-x + u, initial = 1)\nu = zero_order_hold(-0.5*x, sample_time = 0.01)\nlog x\n"
                      "simulate stop = 1, " + settings + "\n");
    ASSERT_EQ(r.summary.status, RunStatus::completed) << settings << ": " << r.summary.message;
    EXPECT_NEAR(r.log.find("x")->values.back(), exact, 1e-9) << settings;
    EXPECT_EQ(r.summary.sample_hits, 101) << settings;
  }
}

TEST(SampleTimes, AnInheritingBlockBetweenTwoRatesIsALocatedErrorNamingBoth) {
  const std::string e = compile_error(
      "a = zero_order_hold(sin(t), sample_time = 0.01)\n"
      "b = zero_order_hold(cos(t), sample_time = [0.025, 0.005])\n"
      "c = a + b\nlog c\n");
  EXPECT_THAT(e, HasSubstr("test.tdl:3:7"));
  EXPECT_THAT(e, HasSubstr("2 different sample times"));
  EXPECT_THAT(e, HasSubstr("discrete 0.01 from zero_order_hold 'a'"));
  EXPECT_THAT(e, HasSubstr("discrete [0.025, 0.005] from zero_order_hold 'b'"));
  EXPECT_THAT(e, HasSubstr("rate_transition"));
  EXPECT_EQ(compile_error("a = zero_order_hold(sin(t), sample_time = 0.01)\n"
                          "b = rate_transition(zero_order_hold(cos(t), sample_time = 0.02), sample_time = 0.01)\nc = a + b\nlog c\n"),
            "");
}

TEST(SampleTimes, BadRatesAreLocatedErrors) {
  EXPECT_THAT(compile_error("y = unit_delay(sin(t))\nlog y\n"), HasSubstr("inherits the sample time continuous"));
  EXPECT_THAT(compile_error("x = unit_delay(x + 1)\nlog x\n"), HasSubstr("give it sample_time"));
  EXPECT_THAT(compile_error("x = integrator(1, sample_time = 0.1)\nlog x\n"), HasSubstr("has continuous states"));
  EXPECT_THAT(compile_error("y = sin(t, sample_time = [0.1, 0.2])\nlog y\n"), HasSubstr("offset must lie in [0, period)"));
  EXPECT_THAT(compile_error("y = band_limited_white_noise()\nlog y\n"), HasSubstr("needs a discrete sample time"));
  const std::string dirac = compile_error("u = zero_order_hold(sin(t), sample_time = 0.1)\nx = integrator(der(u))\nlog x\n");
  EXPECT_THAT(dirac, HasSubstr("test.tdl:2:"));
  EXPECT_THAT(dirac, HasSubstr("Dirac"));
}

TEST(SampleTimes, ARateTooFastForTheRunsTimesIsAClearError) {
  auto loaded = language::load_diagram_text("test.tdl", "k = unit_delay(k + 1, sample_time = 1e-20)\nlog k\nsimulate stop = 10\n");
  auto c = compile(std::move(loaded.diagram));
  try {
    Simulation sim(*c, loaded.settings);
    ADD_FAILURE() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("unit_delay 'k' (test.tdl:1)"));
    EXPECT_THAT(e.what(), HasSubstr("too short"));
  }
}

TEST(SampleTimes, CheckListsEachBlocksRate) {
  auto c = compile_text("x = integrator(-x + u, initial = 1)\nu = zero_order_hold(-x, sample_time = 0.01)\nlog x\n");
  EXPECT_EQ(c->sample_time(c->diagram().find("u")).str(), "discrete 0.01");
  EXPECT_EQ(c->sample_time(c->diagram().find("x")).str(), "continuous");
  ASSERT_EQ(c->discrete_rates().size(), 1u);
  const std::string listing = describe_evaluation(*c);  // what `terminus check` prints
  EXPECT_THAT(listing, HasSubstr("sample times: discrete 0.01\n"));
  EXPECT_THAT(listing, ::testing::ContainsRegex("u +zero_order_hold 1x1 +discrete 0.01 +test.tdl:2:5"));
  EXPECT_THAT(listing, ::testing::ContainsRegex("x +integrator +1x1 +continuous +test.tdl:1:5"));
}

TEST(SampleTimes, APureDiscreteDiagramStepsFromHitToHitAndLogsItsGridFromTheHeldValues) {
  auto r = run_text("k = unit_delay(k + 1, sample_time = 0.1)\ns = sin(t) + k\nlog k, s\nsimulate stop = 1, solver = ode4, step = 0.01, log_step = 0.025\n");
  ASSERT_EQ(r.summary.status, RunStatus::completed) << r.summary.message;
  EXPECT_EQ(r.summary.stats.steps, 0);
  EXPECT_EQ(r.summary.sample_hits, 11);
  ASSERT_EQ(r.log.times.size(), 41u);
  for (size_t i = 0; i < r.log.times.size(); ++i) {
    const double t = r.log.times[i];
    const double held = std::floor(t / 0.1 + 1e-9);  // the hits up to t; k[j] = j at hit j
    EXPECT_EQ(channel(r, "k")[i], held) << t;
    EXPECT_NEAR(channel(r, "s")[i], std::sin(t) + held, 1e-15) << t;
  }
}

}  // namespace
