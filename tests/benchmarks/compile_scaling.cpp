// Loading and compiling large diagrams: a chain of definitions x_i = x_{i-1} + i (two blocks
// a line: the constant and the sum) from 10^4 to 10^6 blocks, the front end and the compiler
// timed separately. Linear time shows as a constant time per block (the "per_block" counter).
#include "core/compiled_diagram.hpp"
#include "core/language/front_end.hpp"
#include "tests/benchmarks/benchmark_support.hpp"

#include <benchmark/benchmark.h>

#include <chrono>
#include <string>

namespace terminus {
namespace {

std::string chain(long lines) {
  std::string text = "x_0 = t\n";
  text.reserve(static_cast<size_t>(lines) * 24);
  for (long i = 1; i <= lines; ++i) text += "x_" + std::to_string(i) + " = x_" + std::to_string(i - 1) + " + " + std::to_string(i) + "\n";
  return text + "log x_" + std::to_string(lines) + "\n";
}

// range(0): blocks; a chain of (blocks - 1) / 2 lines (with the clock, exactly that many blocks).
void CompileChain(benchmark::State& state) {
  const long blocks = state.range(0);
  const std::string text = chain((blocks - 1) / 2);
  double load_seconds = 0, compile_seconds = 0;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    auto loaded = language::load_diagram_text("chain.tdl", text);
    const auto loaded_at = std::chrono::steady_clock::now();
    if (loaded.diagram.size() != blocks) state.SkipWithError("unexpected block count");
    auto compiled = compile(std::move(loaded.diagram));
    const auto compiled_at = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(compiled->evaluation_order().size());
    load_seconds += std::chrono::duration<double>(loaded_at - start).count();
    compile_seconds += std::chrono::duration<double>(compiled_at - loaded_at).count();
    state.PauseTiming();  // tearing down is not compiling
    compiled.reset();
    state.ResumeTiming();
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["load_s"] = load_seconds / n;
  state.counters["compile_s"] = compile_seconds / n;
  state.counters["per_block_us"] = 1e6 * (load_seconds + compile_seconds) / n / static_cast<double>(blocks);
}
BENCHMARK(CompileChain)->Arg(10'001)->Arg(100'001)->Arg(999'999)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
}  // namespace terminus
