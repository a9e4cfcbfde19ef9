// Large states: the engine on dx/dt = -x with x of n = 10^4, 10^5, 10^6 elements, beside the
// same method written by hand as an Eigen loop on one VectorXd (issue 22: the engine should
// cost what the memory traffic costs). Compared per element and evaluation of f, so that an
// adaptive run and its hand-written twin compare even where their step sequences differ.
#include "core/compiled_diagram.hpp"
#include "core/language/front_end.hpp"
#include "core/simulation.hpp"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <utility>

using namespace terminus;

namespace {

// RK4: 100 steps of 1e-3 (400 evaluations), as the issue measured, and 1000, where what a run
// sets up (its vectors faulted in, x0, the log) weighs a tenth as much per evaluation.
constexpr double rk4_step = 1e-3;
constexpr double dp_rtol = 1e-6, dp_atol = 1e-8, dp_stop = 1;

void per_element_evaluation(benchmark::State& state, long evaluations, long n) {
  state.counters["evaluations"] = static_cast<double>(evaluations) / static_cast<double>(state.iterations());
  state.counters["ns_per_element_evaluation"] =
      benchmark::Counter(static_cast<double>(evaluations) * static_cast<double>(n), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

// One run of the engine: x = integrator(-x) with n = 10^6 states, to t = steps * 1e-3 under ode4
// or to t = 1 under ode45. The diagram is compiled once, outside the timing.
struct EngineRun {
  std::unique_ptr<CompiledDiagram> compiled;
  SimulationSettings settings;
  long n;
  EngineRun(long states, const char* solver, long steps) : n(states) {
    auto loaded = language::load_diagram_text("large.tdl", "x = integrator(-x, initial = ones(" + std::to_string(n) + ", 1))\nlog x\n");
    compiled = compile(std::move(loaded.diagram));
    settings = loaded.settings;
    settings.solver = solver;
    settings.stop = settings.solver == "ode4" ? static_cast<double>(steps) * rk4_step : dp_stop;
    settings.solver_options.step = rk4_step;
    settings.solver_options.rtol = dp_rtol;
    settings.solver_options.atol = dp_atol;
    settings.log_step = settings.stop;  // the ends only: this measures the stepping
  }
  // Its evaluations of f, and x_0 at the stop.
  std::pair<long, double> operator()() {
    Simulation sim(*compiled, settings);
    sim.keep(KeptSamples::last);
    RunSummary r = sim.run();
    const std::vector<double>& logged = sim.log().channels[0].values;  // x at the start and at the stop
    return {r.stats.derivative_evaluations, logged[logged.size() - static_cast<size_t>(n)]};
  }
};

// RK4 by hand: its evaluations, and x_0 at the stop.
std::pair<long, double> hand_rk4(long n, long steps) {
  // A run's vectors are the run's, as the engine's are (first touched, and faulted in, by it).
  Vector x = Vector::Ones(n), k1(n), k2(n), k3(n), k4(n), stage(n);
  for (long i = 0; i < steps; ++i) {
    const double h = rk4_step;
    k1 = -x;
    stage = x + (h / 2) * k1;
    k2 = -stage;
    stage = x + (h / 2) * k2;
    k3 = -stage;
    stage = x + h * k3;
    k4 = -stage;
    x += (h / 6) * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  benchmark::DoNotOptimize(x.data());
  return {4 * steps, x[0]};
}

// Dormand & Prince's 5(4) pair by hand (Hairer, Nørsett & Wanner I, II.5, table 5.2), FSAL, the
// error in the max norm scaled by atol + rtol max(|x|, |x_new|), h by the standard controller.
std::pair<long, double> hand_dp45(long n) {
  static const double a[7][6] = {{},
                                 {1.0 / 5},
                                 {3.0 / 40, 9.0 / 40},
                                 {44.0 / 45, -56.0 / 15, 32.0 / 9},
                                 {19372.0 / 6561, -25360.0 / 2187, 64448.0 / 6561, -212.0 / 729},
                                 {9017.0 / 3168, -355.0 / 33, 46732.0 / 5247, 49.0 / 176, -5103.0 / 18656},
                                 {35.0 / 384, 0, 500.0 / 1113, 125.0 / 192, -2187.0 / 6784, 11.0 / 84}};
  static const double e[7] = {71.0 / 57600, 0, -71.0 / 16695, 71.0 / 1920, -17253.0 / 339200, 22.0 / 525, -1.0 / 40};
  Vector x = Vector::Ones(n), stage(n), x_new(n), error(n);  // the run's own, as in hand_rk4
  std::vector<Vector> k(7, Vector(n));
  long evaluations = 1;
  double t = 0, h = 1e-3;
  k[0] = -x;
  while (t < dp_stop) {
    h = std::min(h, dp_stop - t);
    for (int i = 1; i < 7; ++i) {
      stage = x;
      for (int j = 0; j < i; ++j)
        if (a[i][j] != 0) stage += (h * a[i][j]) * k[static_cast<size_t>(j)];
      k[static_cast<size_t>(i)] = -stage;
      ++evaluations;
    }
    x_new = stage;  // the last stage is the solution (FSAL)
    error = (h * e[0]) * k[0];
    for (int j = 2; j < 7; ++j) error += (h * e[j]) * k[static_cast<size_t>(j)];
    const double err = (error.array().abs() / (dp_atol + dp_rtol * x.array().abs().max(x_new.array().abs()))).maxCoeff();
    if (err <= 1) {
      t += h;
      x.swap(x_new);
      k[0].swap(k[6]);
    }
    h *= std::min(5.0, std::max(0.2, 0.9 * std::pow(std::max(err, 1e-10), -0.2)));
  }
  benchmark::DoNotOptimize(x.data());
  return {evaluations, x[0]};
}

void Engine(benchmark::State& state, const char* solver) {
  EngineRun run(state.range(0), solver, state.range(1));
  long evaluations = 0;
  double end_value = 0;
  for (auto _ : state) {
    auto [e, x] = run();
    evaluations += e;
    end_value = x;
  }
  per_element_evaluation(state, evaluations, run.n);
  state.counters["error"] = std::abs(end_value - std::exp(-run.settings.stop));
}

void HandRk4(benchmark::State& state) {
  const long n = state.range(0), steps = state.range(1);
  long evaluations = 0;
  double end_value = 0;
  for (auto _ : state) {
    auto [e, x] = hand_rk4(n, steps);
    evaluations += e;
    end_value = x;
  }
  per_element_evaluation(state, evaluations, n);
  state.counters["error"] = std::abs(end_value - std::exp(-static_cast<double>(steps) * rk4_step));
}

void HandDp45(benchmark::State& state) {
  const long n = state.range(0);
  long evaluations = 0;
  double end_value = 0;
  for (auto _ : state) {
    auto [e, x] = hand_dp45(n);
    evaluations += e;
    end_value = x;
  }
  per_element_evaluation(state, evaluations, n);
  state.counters["error"] = std::abs(end_value - std::exp(-dp_stop));
}

// The engine and its hand-written twin run by turns, each run timed on its own, so that the
// ratio is of runs a second apart (this virtual machine's memory speed drifts by 20% over the
// tens of seconds between separate rows). ratio: the engine's time per element and evaluation
// over the hand loop's, from the sums of their times.
void EngineOverHand(benchmark::State& state, const char* solver) {
  const long n = state.range(0), steps = state.range(1);
  EngineRun engine(n, solver, steps);
  const bool fixed = engine.settings.solver == "ode4";
  double engine_seconds = 0, hand_seconds = 0;
  long engine_evaluations = 0, hand_evaluations = 0;
  auto timed = [](auto&& run, double& seconds, long& evaluations) {
    const auto start = std::chrono::steady_clock::now();
    evaluations += run().first;
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  for (auto _ : state) {
    timed(engine, engine_seconds, engine_evaluations);
    timed([&] { return fixed ? hand_rk4(n, steps) : hand_dp45(n); }, hand_seconds, hand_evaluations);
  }
  const double per = static_cast<double>(n);
  state.counters["engine_ns"] = 1e9 * engine_seconds / (static_cast<double>(engine_evaluations) * per);
  state.counters["hand_ns"] = 1e9 * hand_seconds / (static_cast<double>(hand_evaluations) * per);
  state.counters["ratio"] = state.counters["engine_ns"] / state.counters["hand_ns"];
}

}  // namespace

BENCHMARK_CAPTURE(Engine, ode4, "ode4")->Args({10000, 100})->Args({100000, 100})->Args({1000000, 100})->Args({1000000, 1000})->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);
BENCHMARK(HandRk4)->Args({10000, 100})->Args({100000, 100})->Args({1000000, 100})->Args({1000000, 1000})->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);
BENCHMARK_CAPTURE(Engine, ode45, "ode45")->Args({10000, 0})->Args({100000, 0})->Args({1000000, 0})->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);
BENCHMARK(HandDp45)->Arg(10000)->Arg(100000)->Arg(1000000)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);
BENCHMARK_CAPTURE(EngineOverHand, ode4, "ode4")->Args({1000000, 100})->Args({1000000, 1000})->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(4);
BENCHMARK_CAPTURE(EngineOverHand, ode45, "ode45")->Args({1000000, 0})->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(6);
