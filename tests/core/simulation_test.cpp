// The simulation loop: logging on steps and on a grid, faults that stop a run with
// the block and the time, interrupts, and settings validation.
#include "core/simulation.hpp"
#include "tests/support/diagram_helpers.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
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

// A Runge-Kutta stage's dx/dt is checked in the pass that forms the next stage from it: the fault
// names the stage's time and its block, as a check right after the evaluation would. RK4's stages
// of the step from t = 0.4 (h = 0.1) are at 0.4, 0.45, 0.45 and 0.5.
TEST(Faults, ANaNInAnRk4StageNamesTheStageTimeAndTheBlock) {
  auto middle = run_text("x = integrator(sqrt(0.42 - t), initial = 0)\nlog x\nsimulate stop = 1, solver = ode4, step = 0.1\n");
  EXPECT_EQ(middle.summary.status, RunStatus::failed);
  EXPECT_EQ(middle.summary.message, "at t = 0.45: sqrt 'sqrt(0.42 - t)' (test.tdl:1): sqrt(0.42 - t) holds NaN");
  EXPECT_EQ(middle.log.times.size(), 5u);  // t = 0 .. 0.4
  auto last = run_text("x = integrator(sqrt(0.47 - t) .* x, initial = 1)\nlog x\nsimulate stop = 1, solver = ode4, step = 0.1\n");
  EXPECT_EQ(last.summary.status, RunStatus::failed);
  EXPECT_EQ(last.summary.message, "at t = 0.5: sqrt 'sqrt(0.47 - t)' (test.tdl:1): sqrt(0.47 - t) holds NaN");
}

// Where every log point is a step's end, a fixed step works on the state in place (no previous
// point kept); where one falls between steps, the previous point is kept for the dense output.
// Both take the same steps: on x' = -x, x_n = R(h)^n with RK4's R(h) = 1 - h + h^2/2 - h^3/6 + h^4/24.
TEST(Logging, AFixedStepInPlaceAndWithItsPreviousPointTakeTheSameSteps) {
  const std::string base = "x = integrator(-x, initial = 1)\nlog x\nsimulate stop = 1, solver = ode4, step = 0.05";
  auto in_place = run_text(base + "\n");
  auto between = run_text(base + ", log_step = 0.025\n");
  ASSERT_EQ(in_place.summary.status, RunStatus::completed);
  ASSERT_EQ(between.summary.status, RunStatus::completed);
  ASSERT_EQ(in_place.log.times.size(), 21u);
  ASSERT_EQ(between.log.times.size(), 41u);
  EXPECT_GT(between.summary.output_evaluations, 0);  // the points between steps were interpolated
  const double h = 0.05, R = 1 - h + h * h / 2 - h * h * h / 6 + h * h * h * h / 24;
  for (size_t n = 0; n < 21; ++n) {
    EXPECT_EQ(in_place.log.find("x")->values[n], between.log.find("x")->values[2 * n]) << "step " << n;
    EXPECT_NEAR(in_place.log.find("x")->values[n], std::pow(R, static_cast<double>(n)), 1e-15) << "step " << n;
  }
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

// A block that raises the interrupt flag at its n-th evaluation, inside a step of ode4 (whose
// steps evaluate the diagram 4 times): the run stops at the evaluation after, mid-step. It
// reads the state (and ignores it), so that every evaluation runs it.
class Tripwire final : public Block {
 public:
  Tripwire(std::atomic<bool>& flag, long n) : flag_(flag), n_(n) {
    declare_input("u");
    y_ = declare_output("y", shape_rules::fixed(Shape::scalar()));
  }
  void output(const Context& c) override {
    if (++calls_ == n_) flag_.store(true);
    c.out(y_)(0, 0) = 1;
  }
  long calls() const { return calls_; }

 private:
  std::atomic<bool>& flag_;
  long n_, calls_ = 0;
  OutputPort y_;
};

TEST(Interrupt, AFlagRaisedInsideAStepStopsTheRunThere) {
  std::atomic<bool> stop{false};
  Diagram d;
  auto wire = std::make_unique<Tripwire>(stop, 1 + 4 * 10 + 2);  // the 2nd stage of step 11
  const Tripwire* tripwire = wire.get();
  const int source = d.add(std::move(wire), "tripwire", "wire");
  const int x = d.add("integrator", "x", Params{{"initial", Matrix::Zero(1, 1)}});
  d.connect(d.output(source), d.input(x, 0));
  d.connect(d.output(x), d.input(source, 0));
  d.log("x", d.output(x));
  auto c = compile(std::move(d));
  SimulationSettings s;
  s.stop = 1;
  s.solver = "ode4";
  s.solver_options.step = 0.01;
  Simulation sim(*c, s);
  RunSummary r = sim.run(&stop);
  EXPECT_EQ(r.status, RunStatus::interrupted);
  EXPECT_EQ(tripwire->calls(), 1 + 4 * 10 + 2);  // no evaluation after the one that raised it
  EXPECT_EQ(r.stats.steps, 10);
  EXPECT_DOUBLE_EQ(r.end_time, 0.1);  // the last accepted point
  EXPECT_DOUBLE_EQ(sim.log().times.back(), 0.1);
  EXPECT_NEAR(sim.log().find("x")->values.back(), 0.1, 1e-15);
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
