// The simulation loop: logging on steps and on a grid, faults that stop a run with
// the block and the time, interrupts, and settings validation.
#include "core/simulation.hpp"
#include "tests/support/diagram_helpers.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

using namespace terminus;
using terminus::testing::compile_text;
using terminus::testing::run_text;
using ::testing::HasSubstr;

namespace {

// x' = -2x + sin t has the solution x = (x0 + 1/5) e^{-2t} + (2 sin t - cos t)/5.
const char* decay = "x = integrator(-2*x + sin(t), initial = 1)\nlog x, der(x) as dx\n";
double decay_exact(double t) { return 1.2 * std::exp(-2 * t) + (2 * std::sin(t) - std::cos(t)) / 5; }

TEST(Logging, FixedStepLogsEveryStepByDefault) {
  auto r = run_text(std::string(decay) + "simulate stop = 1, solver = ode4, step = 0.01\n");
  ASSERT_EQ(r.summary.status, RunStatus::completed);
  ASSERT_EQ(r.log.times.size(), 101u);
  for (size_t i = 0; i < r.log.times.size(); ++i) {
    EXPECT_NEAR(r.log.times[i], 0.01 * i, 1e-12);
    EXPECT_NEAR(r.log.find("x")->values[i], decay_exact(r.log.times[i]), 1e-9);
    // der(x) logged is exactly the integrator's input at that point
    double x = r.log.find("x")->values[i];
    EXPECT_NEAR(r.log.find("dx")->values[i], -2 * x + std::sin(r.log.times[i]), 1e-15);
  }
  EXPECT_EQ(r.summary.output_evaluations, 0);
}

TEST(Logging, FixedStepGridAtStepMultiplesCostsNoExtraEvaluations) {
  auto r = run_text(std::string(decay) + "simulate stop = 1, solver = ode4, step = 0.01, log_step = 0.1\n");
  ASSERT_EQ(r.log.times.size(), 11u);
  EXPECT_EQ(r.summary.output_evaluations, 0);
  EXPECT_EQ(r.summary.stats.derivative_evaluations, 1 + 4 * 100);
  for (size_t i = 0; i < 11; ++i) EXPECT_NEAR(r.log.times[i], 0.1 * i, 1e-12);
}

TEST(Logging, AdaptiveGridUsesDenseOutputWithoutShorteningSteps) {
  const std::string base = std::string(decay) + "simulate stop = 5, solver = ode45, rtol = 1e-9, atol = 1e-12";
  auto every_step = run_text(base + "\n");
  auto grid = run_text(base + ", log_step = 0.01\n");
  ASSERT_EQ(grid.log.times.size(), 501u);
  // the same steps with and without the grid
  EXPECT_EQ(grid.summary.stats.steps, every_step.summary.stats.steps);
  EXPECT_LT(grid.summary.stats.steps, 200);
  for (size_t i = 0; i < grid.log.times.size(); ++i) {
    EXPECT_NEAR(grid.log.times[i], 0.01 * i, 1e-12);
    EXPECT_NEAR(grid.log.find("x")->values[i], decay_exact(grid.log.times[i]), 1e-8);
  }
}

TEST(Logging, StopOffTheGridIsLoggedToo) {
  auto r = run_text(std::string(decay) + "simulate stop = 0.25, solver = ode4, step = 0.05, log_step = 0.1\n");
  std::vector<double> expected{0, 0.1, 0.2, 0.25};
  ASSERT_EQ(r.log.times.size(), expected.size());
  for (size_t i = 0; i < expected.size(); ++i) EXPECT_NEAR(r.log.times[i], expected[i], 1e-12);
}

TEST(Faults, InfNamesTheBlockTheTimeAndTheElementAndKeepsTheLog) {
  // log(1 - t) is -Inf at t = 1
  auto r = run_text("x = integrator(log(1 - t), initial = 0)\nlog x\nsimulate stop = 2, solver = ode1, step = 0.25\n");
  EXPECT_EQ(r.summary.status, RunStatus::failed);
  EXPECT_EQ(r.summary.message, "at t = 1: log 'log(1 - t)' (test.tdl:1): log(1 - t) holds -Inf");
  EXPECT_EQ(r.log.times.size(), 4u);  // t = 0 .. 0.75 were logged before the fault
}

TEST(Faults, NaNInAMatrixNamesTheElement) {
  auto r = run_text("x = integrator(sqrt([1, 0.5 - t]), initial = [0, 0])\nlog x\nsimulate stop = 1, solver = ode1, step = 0.25\n");
  EXPECT_EQ(r.summary.status, RunStatus::failed);
  EXPECT_EQ(r.summary.message, "at t = 0.75: sqrt 'sqrt([1, 0.5 - t])' (test.tdl:1): sqrt([1, 0.5 - t]) holds NaN at (1,2)");
}

TEST(Faults, SingularSolveStopsTheRun) {
  auto r = run_text("M = [1, 0; 0, 1 - t]\nx = integrator(M \\ ones(2, 1), initial = zeros(2, 1))\nlog x\n"
                    "simulate stop = 2, solver = ode4, step = 0.25\n");
  EXPECT_EQ(r.summary.status, RunStatus::failed);
  EXPECT_THAT(r.summary.message, HasSubstr("solve 'M \\ ones(2, 1)'"));
  EXPECT_THAT(r.summary.message, HasSubstr("matrix is singular (rcond 0)"));
  EXPECT_THAT(r.summary.message, HasSubstr("at t = 1:"));
}

TEST(Faults, StepSizeCollapseIsReported) {
  // x' = x^2 blows up at t = 1 from x(0) = 1
  auto r = run_text("x = integrator(x .* x, initial = 1)\nlog x\nsimulate stop = 2, solver = ode45\n");
  EXPECT_EQ(r.summary.status, RunStatus::failed);
  EXPECT_NEAR(r.summary.end_time, 1.0, 1e-3);
  EXPECT_TRUE(r.summary.message.find("step size") != std::string::npos || r.summary.message.find("non-finite") != std::string::npos ||
              r.summary.message.find("NaN") != std::string::npos)
      << r.summary.message;
}

TEST(Faults, MaximumStepsIsReported) {
  auto r = run_text(std::string(decay) + "simulate stop = 1, solver = ode4, step = 0.01, max_steps = 10\n");
  EXPECT_EQ(r.summary.status, RunStatus::failed);
  EXPECT_THAT(r.summary.message, HasSubstr("maximum number of steps (10)"));
  EXPECT_NEAR(r.summary.end_time, 0.1, 1e-12);
}

TEST(Interrupt, AFlagStopsTheRunAfterTheCurrentStep) {
  auto c = compile_text(decay);
  SimulationSettings s;
  s.stop = 1;
  s.solver = "ode4";
  s.solver_options.step = 0.01;
  Simulation sim(*c, s);
  std::atomic<bool> stop{true};
  RunSummary r = sim.run(&stop);
  EXPECT_EQ(r.status, RunStatus::interrupted);
  EXPECT_EQ(sim.log().times.size(), 1u);  // the initial point
}

TEST(Settings, RejectsStopBeforeStartAndBadSteps) {
  SimulationSettings s;
  s.stop = -1;
  EXPECT_THROW(validate(s), std::invalid_argument);
  s.stop = 1;
  s.solver = "ode4";
  s.solver_options.step = -1;
  EXPECT_THROW(validate(s), std::invalid_argument);
  s.solver_options.step = 0.1;
  s.log_step = -1;
  EXPECT_THROW(validate(s), std::invalid_argument);
}

}  // namespace
