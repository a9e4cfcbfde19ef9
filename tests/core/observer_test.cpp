// What is logged changes nothing: for every registered solver, the accepted steps and the
// state at the stop time are bitwise the same whether every step is logged, or a grid of
// 0.01 or 0.37 (points inside steps, from the dense output), on the seed's terminal network
// (square-root coordinates and an exact Jacobian under radau5).
#include "core/simulation.hpp"
#include "core/error.hpp"
#include "core/language/front_end.hpp"
#include "tests/support/diagram_helpers.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

using namespace terminus;
using namespace terminus::testing;

namespace {

// A run's accepted steps (their end times), its first logged channel's last sample, and
// what it logged.
struct Steps {
  std::vector<double> times;
  Matrix final_x;
  long logged = 0;
  double last_logged = 0;
  RunSummary summary;
};

Steps run_collecting(language::LoadedDiagram loaded) {
  auto compiled = compile(std::move(loaded.diagram));
  Simulation sim(*compiled, loaded.settings);
  Steps s;
  s.summary = sim.run(nullptr, [&](double t) { s.times.push_back(t); });
  const LogChannel& x = sim.log().channels.front();
  s.final_x = x.sample(x.samples() - 1);
  s.logged = static_cast<long>(sim.log().times.size());
  s.last_logged = sim.log().times.back();
  return s;
}

Steps run_logging(const std::string& solver, double log_step) {
  auto loaded = language::load_diagram_file(source_path("diagrams/inverse_terminal.tdl"));  // X is logged first
  loaded.settings.solver = solver;
  loaded.settings.stop = 1;
  loaded.settings.solver_options.step = 1e-3;
  loaded.settings.solver_options.rtol = 1e-6;
  loaded.settings.solver_options.atol = 1e-8;
  loaded.settings.log_step = log_step;
  Steps s = run_collecting(std::move(loaded));
  EXPECT_EQ(s.summary.status, RunStatus::completed) << solver << ": " << s.summary.message;
  EXPECT_EQ(s.last_logged, 1.0) << solver;
  return s;
}

bool bitwise_equal(const Matrix& a, const Matrix& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() && std::memcmp(a.data(), b.data(), sizeof(double) * a.size()) == 0;
}

TEST(Observers, StepsAndStatesAreTheSameWhateverIsLoggedForEverySolver) {
  for (const std::string& solver : solver_names()) {
    const Steps every = run_logging(solver, 0);
    ASSERT_FALSE(every.times.empty()) << solver;
    for (double grid : {0.01, 0.37}) {
      const Steps logged = run_logging(solver, grid);
      EXPECT_EQ(logged.times, every.times) << solver << " with log_step " << grid;
      EXPECT_TRUE(bitwise_equal(logged.final_x, every.final_x)) << solver << " with log_step " << grid;
      EXPECT_EQ(logged.logged, grid == 0.01 ? 101 : 4) << solver;  // 0, 0.37, 0.74 and the stop time
    }
  }
}

// The same with sample hits and located zero crossings: a discrete controller (0.05 s) on a
// bouncing ball whose floor it moves; the hits, the bounces and the steps between are the same
// whatever the log grid.
Steps run_hybrid(const std::string& solver, double log_step) {
  auto loaded = language::load_diagram_text("hybrid.tdl",
      "h = integrator(v, initial = 3)\n"
      "v = integrator(-9.81 + u, h - floor, -0.8*v, initial = 0, reset = \"falling\", initial_source = \"external\")\n"
      "u = zero_order_hold(-0.5*v, sample_time = 0.05)\nfloor = zero_order_hold(0.1*sin(t), sample_time = [0.1, 0.02])\n"
      "log h\nsimulate stop = 4, rtol = 1e-8, atol = 1e-10, step = 1e-3\n");
  loaded.settings.solver = solver;
  loaded.settings.log_step = log_step;
  Steps s = run_collecting(std::move(loaded));
  EXPECT_EQ(s.summary.status, RunStatus::completed) << solver << ": " << s.summary.message;
  EXPECT_GT(s.summary.sample_hits, 100) << solver;
  if (solver_info(solver).adaptive) EXPECT_GT(s.summary.zero_crossings_located, 3) << solver;
  return s;
}

TEST(Observers, HitsAndLocatedCrossingsAreTheSameWhateverIsLoggedForEverySolver) {
  for (const std::string& solver : solver_names()) {
    const Steps every = run_hybrid(solver, 0);
    for (double grid : {0.01, 0.37}) {
      const Steps logged = run_hybrid(solver, grid);
      EXPECT_EQ(logged.times, every.times) << solver << " with log_step " << grid;
      EXPECT_TRUE(bitwise_equal(logged.final_x, every.final_x)) << solver << " with log_step " << grid;
      EXPECT_EQ(logged.summary.zero_crossings_located, every.summary.zero_crossings_located) << solver;
    }
  }
}

}  // namespace

// An integrator's own atol, per state: with the second state scaled by s = 2^-20 (exact in
// floating point) and its atol scaled with it, an explicit solver's error norms are those of
// the unscaled system to the last bit, so it takes the same steps; with the run's atol for
// both it takes others. radau5 maps each state's atol as RADAU5 maps a vector ATOL.
namespace {

std::vector<double> steps_of(const std::string& text, const std::string& solver, Matrix& final_value) {
  auto loaded = language::load_diagram_text("test.tdl", text);
  loaded.settings.solver = solver;
  loaded.settings.stop = 5;
  loaded.settings.solver_options.rtol = 1e-6;
  loaded.settings.solver_options.atol = 1e-6;
  Steps s = run_collecting(std::move(loaded));
  EXPECT_EQ(s.summary.status, RunStatus::completed) << s.summary.message;
  final_value = s.final_x;
  return s.times;
}

TEST(AbsoluteTolerance, AnIntegratorsOwnPerStateAtolScalesWithItsState) {
  const std::string plain = "y = integrator([y(2); (1 - y(1)^2)*y(2) - y(1)], initial = [2; 0])\nlog y\n";
  const std::string scaled_body = "param s = 9.5367431640625e-07\nz = integrator([z(2)/s; s*((1 - z(1)^2)*(z(2)/s) - z(1))], initial = [2; 0]";
  for (const char* solver : {"ode23", "ode45"}) {
    Matrix y, z, z_run;
    const auto reference = steps_of(plain, solver, y);
    const auto own = steps_of(scaled_body + ", atol = [1e-6; 1e-6*s])\nlog z\n", solver, z);
    const auto run_atol = steps_of(scaled_body + ")\nlog z\n", solver, z_run);
    EXPECT_EQ(own, reference) << solver;
    EXPECT_EQ(z(0, 0), y(0, 0)) << solver;
    EXPECT_EQ(z(1, 0) / 9.5367431640625e-07, y(1, 0)) << solver;
    EXPECT_NE(run_atol, reference) << solver;  // atol 1e-6 for z2 is 2^20 times looser
  }
  // radau5's LU pivots on the scaled rows differently, so only nearly the same steps.
  Matrix y, z;
  const auto reference = steps_of(plain, "radau5", y);
  const auto own = steps_of(scaled_body + ", atol = [1e-6; 1e-6*s])\nlog z\n", "radau5", z);
  EXPECT_NEAR(static_cast<double>(own.size()), static_cast<double>(reference.size()), 0.05 * static_cast<double>(reference.size()));
  EXPECT_NEAR(z(0, 0), y(0, 0), 1e-5);
  EXPECT_NEAR(z(1, 0) / 9.5367431640625e-07, y(1, 0), 1e-5);
}

// `simulate atol = [...]` is MATLAB's AbsTol vector: one entry per state element. Van der
// Pol with y2 scaled by 2^-20 and its atol with it takes the unscaled problem's steps; the
// entries swapped, it does not.
TEST(AbsoluteTolerance, TheRunsPerStateAtolIsMatlabsAbsTolVector) {
  const std::string plain = "y = integrator([y(2); (1 - y(1)^2)*y(2) - y(1)], initial = [2; 0])\nlog y\n";
  const std::string scaled = "param s = 9.5367431640625e-07\nz = integrator([z(2)/s; s*((1 - z(1)^2)*(z(2)/s) - z(1))], initial = [2; 0])\nlog z\n";
  for (const char* solver : {"ode23", "ode45"}) {
    Matrix y, z, swapped;
    const auto reference = steps_of(plain, solver, y);
    EXPECT_EQ(steps_of(scaled + "simulate atol = [1e-6; 1e-6*s]\n", solver, z), reference) << solver;
    EXPECT_NE(steps_of(scaled + "simulate atol = [1e-6*s, 1e-6]\n", solver, swapped), reference) << solver;
    EXPECT_EQ(z(1, 0) / 9.5367431640625e-07, y(1, 0)) << solver;
  }
}

TEST(AbsoluteTolerance, APerStateAtolOfTheWrongLengthIsALocatedError) {
  auto loaded = language::load_diagram_text("test.tdl", "y = integrator(-y, initial = [1; 2])\nlog y\nsimulate atol = [1e-6; 1e-8; 1]\n");
  auto compiled = compile(std::move(loaded.diagram));
  try {
    Simulation sim(*compiled, loaded.settings);
    ADD_FAILURE() << "a 3-entry atol for 2 states was accepted";
  } catch (const DiagramError& e) {
    EXPECT_THAT(e.format(), ::testing::HasSubstr("test.tdl:3:17: error: setting atol has 3 entries, and the state vector has 2 elements"));
  }
  // With two integrators the order of the state is not the user's to know: each takes its own.
  auto two = language::load_diagram_text("test.tdl", "p = integrator(q, initial = 2)\nq = integrator(-p, initial = 0)\nlog p\nsimulate atol = [1e-6; 1e-8]\n");
  auto compiled_two = compile(std::move(two.diagram));
  try {
    Simulation sim(*compiled_two, two.settings);
    ADD_FAILURE() << "a per-state atol over two integrators was accepted";
  } catch (const DiagramError& e) {
    EXPECT_THAT(e.format(), ::testing::HasSubstr("test.tdl:4:17: error: setting atol is one per state element only where one block holds every state; here 2 do"));
  }
  EXPECT_THAT(compile_error("y = integrator(-y, initial = 1)\nsimulate atol = [1e-6; 0]\n"),
              ::testing::HasSubstr("test.tdl:2:17: error: setting 'atol' entry 2 must be positive"));
  EXPECT_THAT(compile_error("y = integrator(-y, initial = 1)\nsimulate rtol = [1e-6; 1e-3]\n"),
              ::testing::HasSubstr("setting 'rtol' must be a number"));
}

TEST(AbsoluteTolerance, AWrongShapeOrANonPositiveAtolIsALocatedError) {
  EXPECT_THAT(compile_error("y = integrator(-y, initial = [1; 2], atol = [1e-6; 1e-6; 1e-6])\n"),
              ::testing::HasSubstr("test.tdl:1:5: error: integrator 'y': parameter 'atol' is 3x1; it must be a scalar or 2x1"));
  EXPECT_THAT(compile_error("y = integrator(-y, initial = 1, atol = 0)\n"), ::testing::HasSubstr("parameter 'atol' must be positive"));
}

}  // namespace
