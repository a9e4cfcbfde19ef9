// The interruptible LU of the implicit solvers' Newton matrices (linear/blocked_lu) against
// Eigen's PartialPivLU on the same matrix: what being able to stop costs.
#include "linear/blocked_lu.hpp"

#include <Eigen/LU>
#include <benchmark/benchmark.h>

#include <complex>

using namespace terminus;

namespace {

template <class Scalar>
void Blocked(benchmark::State& state) {
  using Lu = BlockedLu<Scalar>;
  const typename Lu::Square a = Lu::Square::Random(state.range(0), state.range(0));
  Lu lu;
  long pauses = 0;
  for (auto _ : state) {
    lu.compute(a, [&] { ++pauses; });
    benchmark::DoNotOptimize(lu.packed().data());
  }
  state.counters["pauses"] = static_cast<double>(pauses) / static_cast<double>(state.iterations());
}

template <class Scalar>
void Eigens(benchmark::State& state) {
  using Square = typename BlockedLu<Scalar>::Square;
  const Square a = Square::Random(state.range(0), state.range(0));
  Eigen::PartialPivLU<Square> lu(state.range(0));
  for (auto _ : state) {
    lu.compute(a);
    benchmark::DoNotOptimize(lu.matrixLU().data());
  }
}

}  // namespace

BENCHMARK_TEMPLATE(Blocked, double)->Arg(600)->Arg(1200)->Arg(2400)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);
BENCHMARK_TEMPLATE(Eigens, double)->Arg(600)->Arg(1200)->Arg(2400)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);
BENCHMARK_TEMPLATE(Blocked, std::complex<double>)->Arg(600)->Arg(1200)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);
BENCHMARK_TEMPLATE(Eigens, std::complex<double>)->Arg(600)->Arg(1200)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);
