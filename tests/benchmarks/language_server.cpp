// What the language server does on every keystroke: analyse the whole file (parse, lower,
// compile) for its diagnostics and names. Issue 24 asks for diagnostics within 50 ms of a change
// to a 1,000-line file; the file here is 1,000 lines of the field's kind: 99 instances of the
// figure-2 network (each a subsystem of five blocks, with der()), 897 integrators in a chain.
#include "lsp/document.hpp"
#include "lsp/features.hpp"

#include <benchmark/benchmark.h>

#include <string>

namespace {

std::string thousand_lines() {
  std::string text = "use \"lib/znn.tdl\"\nparam kappa = 5\nA = [sin(3*t), cos(3*t); -cos(3*t), sin(3*t)]\n";
  for (int i = 1; i < 100; ++i) {
    const std::string n = std::to_string(i);
    text += "X" + n + ", E" + n + ", J" + n + " = znn(A + " + n + "*eye(2), eye(2), initial = zeros(2, 2), gain = kappa)\n";
  }
  for (int i = 1; i < 898; ++i) {
    const std::string n = std::to_string(i);
    const std::string previous = i > 1 ? "y" + std::to_string(i - 1) : "X1(1, 1)";
    text += "y" + n + " = integrator(-y" + n + " + sin(t)*" + previous + ", initial = 1)  # state " + n + "\n";
  }
  return text + "log y897\n";
}

void LanguageServerDiagnostics(benchmark::State& state) {
  const std::string text = thousand_lines();
  const std::string path = std::string(TERMINUS_SOURCE_DIR) + "/diagrams/thousand_lines.tdl";
  terminus::language::LoadOptions options;
  size_t diagnostics = 0;
  for (auto _ : state) {
    terminus::lsp::Document d(path, text, options);
    diagnostics += d.diagnostics().size();
    benchmark::DoNotOptimize(d.symbols().data());
  }
  if (diagnostics != 0) state.SkipWithError("the benchmark's file should compile");
  state.counters["lines"] = 1000;
}
BENCHMARK(LanguageServerDiagnostics)->Unit(benchmark::kMillisecond);

void LanguageServerHover(benchmark::State& state) {
  const std::string path = std::string(TERMINUS_SOURCE_DIR) + "/diagrams/thousand_lines.tdl";
  const terminus::lsp::Document d(path, thousand_lines(), {});
  for (auto _ : state) benchmark::DoNotOptimize(terminus::lsp::hover(d, 503, 1));  // y500
}
BENCHMARK(LanguageServerHover)->Unit(benchmark::kMicrosecond);

}  // namespace
