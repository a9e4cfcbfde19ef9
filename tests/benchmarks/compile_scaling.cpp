// Loading and compiling large diagrams, the front end and the compiler timed separately;
// linear time shows as a constant time per block (the "per_block_us" counter).
//  - CompileChain: definitions x_i = x_{i-1} + i, two blocks a line (the constant and the sum);
//    10^5 blocks is 1.4 MB of text, and the 4 MiB file limit stops the chain short of 10^6.
//  - CompileInstances: a subsystem of 100 such lines instantiated N times in a chain (its
//    constants are shared between instances), up to 999,101 blocks in a 0.2 MB file: the
//    documented limits (10^6 blocks, 4 MiB) at their largest.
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

std::string instances(long n) {
  std::string text = "subsystem stage(u) -> (y)\n  y_0 = u\n";
  for (int k = 1; k <= 100; ++k) text += "  y_" + std::to_string(k) + " = y_" + std::to_string(k - 1) + " + " + std::to_string(k) + "\n";
  text += "  y = y_100\nend\ns_0 = t\n";
  for (long i = 1; i <= n; ++i) text += "s_" + std::to_string(i) + " = stage(s_" + std::to_string(i - 1) + ")\n";
  return text + "log s_" + std::to_string(n) + "\n";
}

void load_and_compile(benchmark::State& state, const std::string& text, long blocks) {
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
// range(0): blocks; a chain of (blocks - 1) / 2 lines (with the clock, exactly that many blocks).
void CompileChain(benchmark::State& state) { load_and_compile(state, chain((state.range(0) - 1) / 2), state.range(0)); }
BENCHMARK(CompileChain)->Arg(10'001)->Arg(100'001)->Unit(benchmark::kMillisecond)->Iterations(1);

// range(0): instances; 100 per instance, the 100 shared constants and the clock.
void CompileInstances(benchmark::State& state) { load_and_compile(state, instances(state.range(0)), 100 * state.range(0) + 101); }
BENCHMARK(CompileInstances)->Arg(99)->Arg(990)->Arg(9'990)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
}  // namespace terminus
