// Shared buffers (core/shared_buffers.cpp): an integrator's output is the state itself and its
// only input is written straight into dx/dt, and this changes no result. Checked: where the
// values live after an evaluation (and the values, against x' = -x by hand); that a run of
// every registered solver on networks that share and networks that must not (two readers, a
// producer on t alone, a limited integrator, a chain of integrators, a linear solve, an
// algebraic loop) logs the same samples, bitwise, as the same run with sharing off; that a run's
// signals hold their values after its solver is gone; and that every block writes every
// element of its outputs, which lending storage of others' requires.
#include "core/solvers/solver.hpp"
#include "tests/support/derivative_samples.hpp"
#include "tests/support/diagram_helpers.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace terminus::testing {
namespace {

std::unique_ptr<CompiledDiagram> compile_sharing(const std::string& text, bool share) {
  auto loaded = language::load_diagram_text("test.tdl", text);
  loaded.settings.compile.share_buffers = share;
  return compile(std::move(loaded.diagram), loaded.settings.compile);
}

const Signal& logged(const CompiledDiagram& c, const std::string& name) {
  for (const auto& l : c.diagram().logs())
    if (l.name == name) return c.signal(l.signal);
  throw std::logic_error("not logged: " + name);
}

TEST(SharedBuffers, AnIntegratorsOutputIsTheStateAndItsOnlyInputIsDxDt) {
  auto c = compile_sharing("x = integrator(-2 * x, initial = [1; 2; 3])\nlog x\n", true);
  Vector x(3), xdot(3);
  x << 0.5, -1.5, 4;
  c->evaluate(0.25, x.data(), xdot.data());
  EXPECT_EQ(logged(*c, "x").value().data(), x.data()) << "y is the state, not a copy of it";
  EXPECT_EQ(xdot, Vector(-2 * x)) << "dx/dt = -2 x, written by the gain";
  // The gain wrote dx/dt itself: its output's signal is lent dx/dt's storage.
  const DiagramBlock& integrator = c->diagram().block(c->diagram().find("x"));
  EXPECT_EQ(c->signal(*integrator.inputs[0]).value().data(), xdot.data());

  // Another point, other vectors: the signals follow.
  Vector x2 = Vector::Constant(3, 7.0), xdot2(3);
  c->evaluate(0.5, x2.data(), xdot2.data());
  EXPECT_EQ(logged(*c, "x").value().data(), x2.data());
  EXPECT_EQ(xdot2, Vector::Constant(3, -14.0));
}

TEST(SharedBuffers, AnInputWithTwoReadersIsNotLent) {
  auto c = compile_sharing("u = -x\nx = integrator(u, initial = [1; 2])\nv = 2 * u\nlog x, v\n", true);
  Vector x(2), xdot(2);
  x << 3, 5;
  c->evaluate(0, x.data(), xdot.data());
  const DiagramBlock& integrator = c->diagram().block(c->diagram().find("x"));
  EXPECT_NE(c->signal(*integrator.inputs[0]).value().data(), xdot.data()) << "v reads u too";
  EXPECT_EQ(xdot, Vector(-x));
  EXPECT_EQ(Matrix(logged(*c, "v").value()), Matrix(-2 * x));
}

// Runs `text` with every registered solver, sharing and not, and compares the logs bitwise.
void expect_same_runs(const std::string& text) {
  for (const std::string& solver : solver_names()) {
    SCOPED_TRACE(solver);
    const std::string full = text + "simulate stop = 0.5, solver = " + solver + ", step = 1e-3, rtol = 1e-6, atol = 1e-9, log_step = 0.05\n";
    RunResult runs[2];
    for (bool share : {true, false}) {
      auto loaded = language::load_diagram_text("test.tdl", full);
      loaded.settings.compile.share_buffers = share;
      RunResult& r = runs[share ? 0 : 1];
      r.compiled = compile(std::move(loaded.diagram), loaded.settings.compile);
      Simulation sim(*r.compiled, loaded.settings);
      r.summary = sim.run();
      r.log = sim.log();
    }
    // A run that fails (radau5_fixed's Newton iteration at an integrator's limit) fails alike.
    ASSERT_EQ(runs[0].summary.status, runs[1].summary.status) << runs[0].summary.message << "\n" << runs[1].summary.message;
    EXPECT_EQ(runs[0].summary.message, runs[1].summary.message);
    ASSERT_EQ(runs[0].log.times, runs[1].log.times);
    ASSERT_EQ(runs[0].log.channels.size(), runs[1].log.channels.size());
    for (size_t i = 0; i < runs[0].log.channels.size(); ++i)
      EXPECT_EQ(runs[0].log.channels[i].values, runs[1].log.channels[i].values) << runs[0].log.channels[i].name;
    EXPECT_EQ(runs[0].summary.stats.derivative_evaluations, runs[1].summary.stats.derivative_evaluations);
  }
}

TEST(SharedBuffers, RunsAreBitwiseTheSameWithAndWithoutSharing) {
  // Shared: x' = -x; two integrators in a chain (y is lent the state, and is the other's u).
  expect_same_runs("x = integrator(-x, initial = [1; -2; 3])\nlog x\n");
  expect_same_runs("u = -x\nx = integrator(u, initial = [1; 2])\nlog x, u\n");  // u is lent dx/dt, and logged
  expect_same_runs("p = integrator(v, initial = 1)\nv = integrator(-4 * p, initial = 0)\nlog p, v\n");
  // A producer on t alone (skipped where t repeats), and an input read twice: not lent.
  expect_same_runs("x = integrator(sin(3 * t) * [1; 2], initial = [0; 0])\nlog x\n");
  expect_same_runs("u = -x + cos(t)\nx = integrator(u, initial = [1; 0.5])\nz = integrator(u, initial = [0; 0])\nlog x, z\n");
  // A limited integrator (its output is not its state), a linear solve, an algebraic loop.
  expect_same_runs("x = integrator(1 + 0.1 * t, initial = 0, upper = 0.2)\nlog x\n");
  expect_same_runs("M = [3 + sin(t), 1; 1, 4]\nx = integrator(-(M \\ x), initial = [1; 2])\nlog x\n");
  expect_same_runs("M = [3 + sin(t), 1; 1, 4]\nx = integrator(M \\ (-x), initial = [1; 2])\nlog x\n");  // the solve is its u
  expect_same_runs("x = integrator(-z, initial = 1)\nz = 0.5 * z + x\nlog x, z\n");
}

TEST(SharedBuffers, TheSignalsKeepTheirValuesAfterTheRun) {
  auto loaded = language::load_diagram_text("test.tdl", "x = integrator(-x, initial = [1; 2])\nlog x\nsimulate stop = 1, solver = ode45\n");
  auto c = compile(std::move(loaded.diagram), loaded.settings.compile);
  Matrix last;
  {
    Simulation sim(*c, loaded.settings);
    ASSERT_EQ(sim.run().status, RunStatus::completed);
    last = sim.log().channels[0].sample(sim.log().channels[0].samples() - 1);
  }
  const Signal& x = logged(*c, "x");
  EXPECT_TRUE(x.owns_value()) << "the solver's vectors are gone";
  EXPECT_EQ(Matrix(x.value()), last);
  EXPECT_NEAR(last(1), 2 * std::exp(-1.0), 1e-5);
}

// A block's output() and output_derivative() write every element of their outputs: the engine
// may lend an output storage that holds anything (another stage's dx/dt). Every block's
// derivative sample is compiled twice, its signals filled with NaN in one and with 1e300 in the
// other before an evaluation (sharing off, so that no state is filled through a lent output):
// every signal must come out the same in both (some are NaN by rule: a settling time not yet reached).
TEST(SharedBuffers, EveryBlockWritesEveryElementOfItsOutputs) {
  for (const DerivativeSample& sample : derivative_samples()) {
    if (sample.discrete) continue;  // held between hits: not computed at every evaluation
    SCOPED_TRACE(sample.block + ": " + sample.definition);
    const std::string text = std::string(derivative_sample_inputs) + sample.definition + "\nlog y" + (sample.refused ? "" : ", der(y)") + "\n";
    std::vector<Matrix> values[2];
    for (int run = 0; run < 2; ++run) {
      auto c = compile_sharing(text, false);
      std::vector<const Signal*> filled;
      for (const CompiledDiagram::Node& n : c->evaluation_order()) {
        if (c->is_constant(n.block) || c->sample_time(n.block).is_discrete()) continue;
        for (int p = 0; p < c->diagram().block(n.block).block->output_count(); ++p) {
          Signal& s = c->buffer({n.block, p, n.order});
          if (s.shape.sparse) continue;
          s.value().setConstant(run == 0 ? std::numeric_limits<double>::quiet_NaN() : 1e300);
          filled.push_back(&s);
        }
      }
      Vector x, xdot(c->state_size());
      c->initial_state(x);
      c->evaluate(0.7, x.data(), xdot.data());
      for (const Signal* s : filled) values[run].push_back(s->value());
    }
    ASSERT_EQ(values[0].size(), values[1].size());
    for (size_t i = 0; i < values[0].size(); ++i) {
      const Matrix &a = values[0][i], &b = values[1][i];
      EXPECT_TRUE((a.array() == b.array() || (a.array().isNaN() && b.array().isNaN())).all())
          << "a signal of " << a.rows() << "x" << a.cols() << " keeps what its storage held:\n" << a << "\nagainst\n" << b;
    }
  }
}

}  // namespace
}  // namespace terminus::testing
