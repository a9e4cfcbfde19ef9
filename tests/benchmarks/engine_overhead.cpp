// Engine overhead: the figure-2 network from its .tdl file with ode4, against the same
// equations, method and step written by hand in C++ with Eigen, measured in one process.
#include "core/compiled_diagram.hpp"
#include "core/language/front_end.hpp"
#include "core/simulation.hpp"
#include "tests/benchmarks/benchmark_support.hpp"

// The same network as `terminus generate` writes it (tests/benchmarks/CMakeLists.txt).
#include "figure2.hpp"
#include "puma560.hpp"

#include <benchmark/benchmark.h>

#include <cmath>

using namespace terminus;

namespace {

const double kappa = 5, delta = 0.5, h = 1e-4;

// dX/dt of eq. (21) for A = [sin 3t, cos 3t; -cos 3t, sin 3t], by hand, with matrices of
// type M and the LU factorisation Lu. Three versions are measured:
// - MatrixXd with PartialPivLU<MatrixXd>: the loop with run-time sizes, as the engine has
//   them; the reference;
// - MatrixXd with PartialPivLU<Matrix2d>: the same, solving with the fixed-size LU the engine
//   picks for n = 2 (linear/dense_lu.hpp), so that what is left is the engine's own cost;
// - Matrix2d throughout: sizes known at compile time, which bounds what any engine reaches.
template <class M, class Lu>
struct HandWritten {
  using MatrixType = M;
  M a = M::Zero(2, 2), da = M::Zero(2, 2), e = M::Zero(2, 2), s = M::Zero(2, 2), rhs = M::Zero(2, 2);
  Lu lu{2};
  void derivative(double t, const M& x, M& dx) {
    const double sn = std::sin(3 * t), cs = std::cos(3 * t);
    a << sn, cs, -cs, sn;
    da << 3 * cs, -3 * sn, 3 * sn, 3 * cs;
    e.noalias() = a * x;
    e.diagonal().array() -= 1.0;
    for (Index i = 0; i < 4; ++i) {
      const double m = std::abs(e(i));
      s(i) = std::copysign(std::sqrt(m / (m + 1 / delta)), e(i));
    }
    rhs.noalias() = -da * x;
    rhs -= kappa * s;
    lu.compute(a);
    if constexpr (M::RowsAtCompileTime == Eigen::Dynamic && Lu::MatrixType::RowsAtCompileTime == 2) {
      // column by column, as the engine solves: Eigen unrolls fixed-size vector solves only
      for (Index j = 0; j < 2; ++j)
        Eigen::Map<Eigen::Vector2d>(dx.col(j).data()) = lu.solve(Eigen::Map<const Eigen::Vector2d>(rhs.col(j).data()));
    } else {
      dx.noalias() = lu.solve(rhs);
    }
  }
};
using DynamicSize = HandWritten<Matrix, Eigen::PartialPivLU<Matrix>>;
using DynamicSizeSameLu = HandWritten<Matrix, Eigen::PartialPivLU<Eigen::Matrix2d>>;
using FixedSize = HandWritten<Eigen::Matrix2d, Eigen::PartialPivLU<Eigen::Matrix2d>>;

template <class F>
void HandWrittenLoop(benchmark::State& state) {
  using M = typename F::MatrixType;
  const long steps = state.range(0);
  F f;
  M x = M::Zero(2, 2), k1 = x, k2 = x, k3 = x, k4 = x, tmp = x;
  for (auto _ : state) {
    x.setZero();
    for (long i = 0; i < steps; ++i) {
      const double t = i * h;
      f.derivative(t, x, k1);
      tmp = x + (h / 2) * k1;
      f.derivative(t + h / 2, tmp, k2);
      tmp = x + (h / 2) * k2;
      f.derivative(t + h / 2, tmp, k3);
      tmp = x + h * k3;
      f.derivative(t + h, tmp, k4);
      x += (h / 6) * (k1 + 2 * k2 + 2 * k3 + k4);
    }
    benchmark::DoNotOptimize(x.data());
  }
  state.counters["ns_per_evaluation"] =
      benchmark::Counter(static_cast<double>(4 * steps) * state.iterations(), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  const double end = steps * h;
  Matrix exact(2, 2);  // X* = A(t)'
  exact << std::sin(3 * end), -std::cos(3 * end), std::cos(3 * end), std::sin(3 * end);
  state.counters["final_error_norm"] = (Matrix(x) - exact).norm();
}
void HandWrittenRk4(benchmark::State& state) { HandWrittenLoop<DynamicSize>(state); }
void HandWrittenSameLuRk4(benchmark::State& state) { HandWrittenLoop<DynamicSizeSameLu>(state); }
void HandWrittenFixedSizeRk4(benchmark::State& state) { HandWrittenLoop<FixedSize>(state); }

// The diagram, logging X, X_true, E and J_E every range(1) steps (0: only at the ends).
void EngineRk4(benchmark::State& state) {
  const long steps = state.range(0), log_every = state.range(1);
  auto loaded = language::load_diagram_file(source_directory() + "/diagrams/inverse_terminal.tdl");
  auto compiled = compile(std::move(loaded.diagram));
  SimulationSettings s = loaded.settings;
  s.stop = steps * h;
  s.log_step = log_every ? log_every * h : s.stop;
  long evaluations = 0;
  size_t samples = 0;
  for (auto _ : state) {
    Simulation sim(*compiled, s);
    RunSummary r = sim.run();
    evaluations += r.stats.derivative_evaluations;
    samples = sim.log().times.size();
    benchmark::DoNotOptimize(r.end_time);
  }
  state.counters["ns_per_evaluation"] = benchmark::Counter(static_cast<double>(evaluations), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["logged_samples"] = static_cast<double>(samples);
}

// A generated model (terminus generate), initialised and stepped range(0) times each iteration;
// its step includes its outputs and the copies of the logged signals into its members.
template <class Model, class Initialize, class Step>
void step_generated(benchmark::State& state, Model& m, Initialize initialize, Step step) {
  const long steps = state.range(0);
  for (auto _ : state) {
    initialize(m);
    for (long i = 0; i < steps; ++i) step(m);
    if (m.status != 0) state.SkipWithError(m.fault_message);
    benchmark::ClobberMemory();
  }
}

void GeneratedRk4(benchmark::State& state) {
  static figure2_model m;
  step_generated(state, m, [](figure2_model& model) { return figure2_initialize(model); }, figure2_step);
  state.counters["ns_per_evaluation"] =
      benchmark::Counter(static_cast<double>(4 * state.range(0)) * state.iterations(), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  Eigen::Matrix2d exact;  // X* = A(t)'
  exact << std::sin(3 * m.time), -std::cos(3 * m.time), std::cos(3 * m.time), std::sin(3 * m.time);
  state.counters["final_error_norm"] = (m.X - exact).norm();
}

// The PUMA560 planner of section 4 (diagrams/puma560_rmp.tdl), ode4 at 1e-4 over its 6 s:
// generated and through the engine, the time per step.
void GeneratedPuma560Rk4(benchmark::State& state) {
  static puma560_model m;
  step_generated(state, m, [](puma560_model& model) { return puma560_initialize(model); }, puma560_step);
  state.counters["time_per_step"] =
      benchmark::Counter(static_cast<double>(state.range(0)) * state.iterations(), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["final_position_error"] = m.position_error.norm();
}
void EnginePuma560Rk4(benchmark::State& state) {
  const long steps = state.range(0);
  auto loaded = language::load_diagram_file(source_directory() + "/diagrams/puma560_rmp.tdl");
  auto compiled = compile(std::move(loaded.diagram));
  SimulationSettings s = loaded.settings;
  s.stop = steps * h;
  s.log_step = s.stop;
  for (auto _ : state) {
    Simulation sim(*compiled, s);
    benchmark::DoNotOptimize(sim.run().end_time);
  }
  state.counters["time_per_step"] =
      benchmark::Counter(static_cast<double>(steps) * state.iterations(), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

}  // namespace

// 10^6 steps (4 * 10^6 evaluations), as the issue asks; stop = 100 s. Five repetitions each,
// reported as mean, median and spread: this machine's speed swings by up to 40% within
// minutes, and the median of each is what BENCHMARKS.md compares.
BENCHMARK(HandWrittenRk4)->Arg(1000000)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2)->Repetitions(5)->ReportAggregatesOnly(true);
BENCHMARK(HandWrittenSameLuRk4)->Arg(1000000)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2)->Repetitions(5)->ReportAggregatesOnly(true);
BENCHMARK(HandWrittenFixedSizeRk4)->Arg(1000000)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2)->Repetitions(5)->ReportAggregatesOnly(true);
BENCHMARK(GeneratedRk4)->Arg(1000000)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2)->Repetitions(5)->ReportAggregatesOnly(true);
BENCHMARK(GeneratedPuma560Rk4)->Arg(60000)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2)->Repetitions(5)->ReportAggregatesOnly(true);
BENCHMARK(EnginePuma560Rk4)->Arg(60000)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2)->Repetitions(5)->ReportAggregatesOnly(true);
BENCHMARK(EngineRk4)->Args({1000000, 0})->Args({1000000, 100})->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2)->Repetitions(5)->ReportAggregatesOnly(true);
