// Sparse scaling: the Zhang network (asymptotic, lib/znn.tdl) for M(t) x = b on n = k^2
// unknowns. SPD: M = laplacian2d(k, k) + (2 + sin t) I, solved by CHOLMOD. Nonsymmetric:
// the same plus (1 + cos t) times a first-difference matrix, solved by KLU. Each is set
// against one bare numeric factorisation plus solve of the same matrix by the same solver
// code, measured here; and the same network with a dense M (LU) for small n.
#include "linear/factorisation_choice.hpp"
#include "linear/linear_solvers.hpp"
#include "core/compiled_diagram.hpp"
#include "core/language/front_end.hpp"
#include "core/simulation.hpp"
#include "tests/benchmarks/benchmark_support.hpp"
#include "tests/support/test_matrices.hpp"

#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <cmath>

using namespace terminus;

namespace {

enum Case { spd = 0, nonsymmetric = 1 };

std::string matrix_text(long k, Case c, bool dense) {
  const std::string n = std::to_string(k * k), ks = std::to_string(k);
  std::string text = dense ? "L = kron(eye(" + ks + "), T) + kron(T, eye(" + ks + "))\nT = tridiag_dense\n" : "L = laplacian2d(" + ks + ", " + ks + ")\n";
  if (dense) {
    std::string t = "T = [";
    for (long i = 0; i < k; ++i) {
      for (long j = 0; j < k; ++j) t += std::string(j ? ", " : "") + (i == j ? "2" : std::labs(i - j) == 1 ? "-1" : "0");
      t += i + 1 < k ? "; " : "]\n";
    }
    text = "L = kron(eye(" + ks + "), T) + kron(T, eye(" + ks + "))\n" + t;
  }
  const std::string identity = dense ? "eye(" + n + ")" : "speye(" + n + ")";
  text += "M = L + (2 + sin(t))*" + identity;
  if (c == nonsymmetric) text += dense ? " + (1 + cos(t))*D\nD = eye(" + n + ") - [zeros(1, " + n + "); eye(" + std::to_string(k * k - 1) +
                                            "), zeros(" + std::to_string(k * k - 1) + ", 1)]"
                                       : " + (1 + cos(t))*tridiag(" + n + ", -1, 1, 0)";
  return text + "\n";
}

// The sparse factorisation of each case unless one is named: CHOLMOD for SPD, KLU otherwise.
const char* method_of(Case c, bool dense, const char* method) { return dense ? "lu" : method ? method : c == spd ? "cholmod" : "klu"; }

std::string network(long k, Case c, bool dense, const char* sparse_method) {
  const std::string n = std::to_string(k * k);
  const char* method = method_of(c, dense, sparse_method);
  return "use \"" + source_directory() + "/diagrams/lib/znn.tdl\"\n" + matrix_text(k, c, dense) + "b = ones(" + n + ", 1)\n" +
         "x, E, J = znn_linear(M, b, initial = zeros(" + n + ", 1), gain = 10, method = \"" + method + "\")\nlog J\n";
}

double peak_rss_mb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024.0;
}

// The network, ode4, two steps (one at n = 10^6): derivative evaluations of the whole diagram.
void Network(benchmark::State& state, Case c, bool dense, const char* method = nullptr) {
  const long k = state.range(0);
  auto loaded = language::load_diagram_text("sparse_scaling.tdl", network(k, c, dense, method));
  auto compiled = compile(std::move(loaded.diagram));
  SimulationSettings s;
  s.stop = k >= 1000 ? 1e-3 : 2e-3;  // n = 10^6: one step (five evaluations), KLU takes minutes per factorisation
  s.solver = "ode4";
  s.solver_options.step = 1e-3;
  long evaluations = 0;
  double factor_nonzeros = 0;
  for (auto _ : state) {
    Simulation sim(*compiled, s);
    RunSummary r = sim.run();
    if (r.status != RunStatus::completed) state.SkipWithError(r.message.c_str());
    evaluations += r.stats.derivative_evaluations;
  }
  const Diagram& d = compiled->diagram();
  for (int b = 0; b < d.size(); ++b)
    for (const auto& st : d.block(b).block->statistics())
      if (st.name == "factor_nonzeros") factor_nonzeros = st.value;
  state.counters["n"] = static_cast<double>(k * k);
  state.counters["s_per_evaluation"] = benchmark::Counter(static_cast<double>(evaluations), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["factor_MB"] = factor_nonzeros * 12 / 1e6;  // a double and an index per entry
  state.counters["state_MB"] = static_cast<double>(k * k) * 8 / 1e6;
  state.counters["peak_rss_MB"] = peak_rss_mb();
}

// One numeric refactorisation and solve of the same M(t) by the same solver, as the block does.
void BareFactorisation(benchmark::State& state, Case c, const char* method = nullptr) {
  const long k = state.range(0);
  auto compiled = compile(language::load_diagram_text("matrix.tdl", matrix_text(k, c, false) + "log M\n").diagram);
  Vector x0, xdot;
  compiled->initial_state(x0);
  compiled->evaluate(0.3, x0.data(), xdot.data());
  const Signal& m = compiled->signal(compiled->diagram().logs()[0].signal);
  const std::string chosen = method_of(c, false, method);
  auto solver = make_linear_solver(chosen, true, 1e-14);
  solver->analyse(m);
  Matrix b = Matrix::Ones(k * k, 1), x(k * k, 1);
  // The first factorisation pivots afresh (klu_factor); the timed ones are refactorisations
  // with that pivot order (klu_refactor), as on every later evaluation of the network.
  solver->factor(m);
  for (auto _ : state) {
    solver->factor(m);
    solver->solve(b, x);
    benchmark::DoNotOptimize(x.data());
  }
  state.counters["n"] = static_cast<double>(k * k);
  state.counters["s_per_evaluation"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  const FactorisationEstimate e = estimate_factorisation(m.sparse);  // what the automatic choice reads
  state.counters["amd_flops"] = e.flops;
  state.counters["fill"] = e.fill;
}

// A circuit's nodal matrix (tests/support/test_matrices.hpp) of n nodes, by the named factorisation.
void CircuitFactorisation(benchmark::State& state, const char* method) {
  Signal m;
  m.sparse = test_matrices::circuit(static_cast<int>(state.range(0)));
  m.shape = {m.sparse.rows(), m.sparse.cols(), true};
  auto solver = make_linear_solver(method, true, 1e-14);
  solver->analyse(m);
  Matrix b = Matrix::Ones(m.sparse.rows(), 1), x;
  solver->factor(m);
  for (auto _ : state) {
    solver->factor(m);
    solver->solve(b, x);
    benchmark::DoNotOptimize(x.data());
  }
  const FactorisationEstimate e = estimate_factorisation(m.sparse);
  state.counters["amd_flops"] = e.flops;
  state.counters["fill"] = e.fill;
}

}  // namespace

BENCHMARK_CAPTURE(CircuitFactorisation, klu, "klu")->Arg(100000)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(5);
BENCHMARK_CAPTURE(CircuitFactorisation, umfpack, "umfpack")->Arg(100000)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(5);

// n = 10^4 and 10^5 (k = 100, 316), and 10^6 (k = 1000): `make benchmark` runs each 10^6 case in
// a process of its own, for its peak memory (they take minutes, see BENCHMARKS.md).
BENCHMARK_CAPTURE(Network, spd_cholmod, spd, false)->Arg(100)->Arg(316)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);
BENCHMARK_CAPTURE(Network, spd_cholmod, spd, false)->Arg(1000)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);
BENCHMARK_CAPTURE(BareFactorisation, spd_cholmod, spd)->Arg(100)->Arg(316)->Arg(1000)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);
BENCHMARK_CAPTURE(Network, nonsymmetric_klu, nonsymmetric, false)->Arg(100)->Arg(316)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);
BENCHMARK_CAPTURE(Network, nonsymmetric_klu, nonsymmetric, false)->Arg(1000)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);
BENCHMARK_CAPTURE(BareFactorisation, nonsymmetric_klu, nonsymmetric)->Arg(100)->Arg(316)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);
BENCHMARK_CAPTURE(BareFactorisation, nonsymmetric_klu, nonsymmetric)->Arg(1000)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);
BENCHMARK_CAPTURE(Network, dense_lu, spd, true)->Arg(10)->Arg(20)->Arg(30)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);
BENCHMARK_CAPTURE(Network, nonsymmetric_umfpack, nonsymmetric, false, "umfpack")->Arg(100)->Arg(316)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);
BENCHMARK_CAPTURE(Network, nonsymmetric_umfpack, nonsymmetric, false, "umfpack")->Arg(1000)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);
BENCHMARK_CAPTURE(BareFactorisation, nonsymmetric_umfpack, nonsymmetric, "umfpack")->Arg(100)->Arg(316)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);
BENCHMARK_CAPTURE(BareFactorisation, nonsymmetric_umfpack, nonsymmetric, "umfpack")->Arg(1000)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);
// The same grids through each other factorisation, and through the automatic choice.
BENCHMARK_CAPTURE(BareFactorisation, spd_klu, spd, "klu")->Arg(100)->Arg(316)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);
BENCHMARK_CAPTURE(BareFactorisation, spd_umfpack, spd, "umfpack")->Arg(100)->Arg(316)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);
BENCHMARK_CAPTURE(Network, spd_klu, spd, false, "klu")->Arg(100)->Arg(316)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);
BENCHMARK_CAPTURE(Network, spd_auto, spd, false, "auto")->Arg(100)->Arg(316)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);
BENCHMARK_CAPTURE(Network, nonsymmetric_auto, nonsymmetric, false, "auto")->Arg(100)->Arg(316)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);
BENCHMARK_CAPTURE(Network, nonsymmetric_auto, nonsymmetric, false, "auto")->Arg(1000)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);
// The calibration of cholmod_from_flops and umfpack_from_flops (linear/factorisation_choice.hpp): KLU against the
// supernodal factorisations on grids from 2,500 to 40,000 unknowns.
BENCHMARK_CAPTURE(BareFactorisation, calibration_spd_klu, spd, "klu")->Arg(50)->Arg(71)->Arg(141)->Arg(200)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(5);
BENCHMARK_CAPTURE(BareFactorisation, calibration_spd_cholmod, spd, "cholmod")->Arg(50)->Arg(71)->Arg(141)->Arg(200)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(5);
BENCHMARK_CAPTURE(BareFactorisation, calibration_nonsymmetric_klu, nonsymmetric, "klu")->Arg(50)->Arg(71)->Arg(141)->Arg(200)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(5);
BENCHMARK_CAPTURE(BareFactorisation, calibration_nonsymmetric_umfpack, nonsymmetric, "umfpack")->Arg(50)->Arg(71)->Arg(141)->Arg(200)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(5);
BENCHMARK_CAPTURE(Network, small_spd_cholmod, spd, false)->Arg(10)->Arg(20)->Arg(30)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);
