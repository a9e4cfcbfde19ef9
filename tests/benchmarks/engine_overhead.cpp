// Engine overhead: the figure-2 network from its .tdl file with ode4, against the same
// equations, method and step written by hand in C++ with Eigen, measured in one process.
#include "core/compiled_diagram.hpp"
#include "core/language/front_end.hpp"
#include "core/simulation.hpp"
#include "tests/benchmarks/benchmark_support.hpp"

#include <benchmark/benchmark.h>

#include <cmath>

using namespace terminus;

namespace {

const double kappa = 5, delta = 0.5, h = 1e-4;

// dX/dt of eq. (21) for A = [sin 3t, cos 3t; -cos 3t, sin 3t], by hand.
struct HandWritten {
  Matrix a = Matrix(2, 2), da = Matrix(2, 2), e = Matrix(2, 2), s = Matrix(2, 2), rhs = Matrix(2, 2);
  Eigen::PartialPivLU<Matrix> lu{2};
  void derivative(double t, const Matrix& x, Matrix& dx) {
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
    dx.noalias() = lu.solve(rhs);
  }
};

// The dynamic-size loop, but solving with the fixed-size LU the engine picks for n = 2
// (blocks/dense_lu.hpp): what is left between it and the engine is the engine's own cost.
struct HandWrittenSameLu : HandWritten {
  Eigen::PartialPivLU<Eigen::Matrix2d> small_lu;
  void derivative(double t, const Matrix& x, Matrix& dx) {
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
    small_lu.compute(Eigen::Map<const Eigen::Matrix2d>(a.data()));
    for (Index j = 0; j < 2; ++j) Eigen::Map<Eigen::Vector2d>(dx.col(j).data()) = small_lu.solve(Eigen::Map<const Eigen::Vector2d>(rhs.col(j).data()));
  }
};

template <class F>
void HandWrittenLoop(benchmark::State& state) {
  const long steps = state.range(0);
  F f;
  Matrix x = Matrix::Zero(2, 2), k1(2, 2), k2(2, 2), k3(2, 2), k4(2, 2), tmp(2, 2);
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
  state.counters["final_error_norm"] = (x - Matrix((Matrix(2, 2) << std::sin(3 * steps * h), -std::cos(3 * steps * h),
                                                    std::cos(3 * steps * h), std::sin(3 * steps * h)).finished())).norm();
}
void HandWrittenRk4(benchmark::State& state) { HandWrittenLoop<HandWritten>(state); }
void HandWrittenSameLuRk4(benchmark::State& state) { HandWrittenLoop<HandWrittenSameLu>(state); }

// The same loop as an expert writes it knowing n = 2 at compile time: Matrix2d throughout
// (unrolled by Eigen, no heap, no size checks). Not the reference, which has the
// sizes at run time as the engine has; it bounds what any engine could reach.
struct HandWrittenFixed {
  using M2 = Eigen::Matrix2d;
  M2 a, da, e, s, rhs;
  Eigen::PartialPivLU<M2> lu;
  void derivative(double t, const M2& x, M2& dx) {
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
    dx.noalias() = lu.solve(rhs);
  }
};

void HandWrittenFixedSizeRk4(benchmark::State& state) {
  const long steps = state.range(0);
  HandWrittenFixed f;
  Eigen::Matrix2d x, k1, k2, k3, k4, tmp;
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
  state.counters["final_error_norm"] = (x - Eigen::Matrix2d((Eigen::Matrix2d() << std::sin(3 * steps * h), -std::cos(3 * steps * h),
                                                             std::cos(3 * steps * h), std::sin(3 * steps * h)).finished())).norm();
}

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

}  // namespace

// 10^6 steps (4 * 10^6 evaluations), as the issue asks; stop = 100 s.
BENCHMARK(HandWrittenRk4)->Arg(1000000)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2);
BENCHMARK(HandWrittenSameLuRk4)->Arg(1000000)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2);
BENCHMARK(HandWrittenFixedSizeRk4)->Arg(1000000)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2);
BENCHMARK(EngineRk4)->Args({1000000, 0})->Args({1000000, 100})->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2);
