// libFuzzer target: any bytes, as a diagram file, are parsed, lowered and compiled;
// whatever is wrong must come back as a DiagramError, never a crash, a hang or a
// sanitizer report. A compiled diagram is also evaluated once, and written as generated
// code. The same bytes are formatted (what formats must parse and format to itself) and
// opened by the language server, which is asked for hover, completion and signature help at
// a few places.
#include "core/codegen/generate.hpp"
#include "core/compiled_diagram.hpp"
#include "core/error.hpp"
#include "core/language/format.hpp"
#include "core/language/front_end.hpp"
#include "core/language/parser.hpp"
#include "lsp/document.hpp"
#include "lsp/features.hpp"

#include <cstddef>
#include <cstdint>
#include <string>

namespace {

void format_and_check(const std::string& text) {
  using namespace terminus;
  std::vector<Diagnostic> errors;
  const auto once = language::format_diagram("fuzz.tdl", text, errors);
  if (!once) return;
  std::vector<Diagnostic> again;
  language::parse(std::make_shared<const SourceFile>(SourceFile{"fuzz.tdl", *once}), again);
  if (!again.empty()) __builtin_trap();  // the layout made a file that parsed one that does not
  const auto twice = language::format_diagram("fuzz.tdl", *once, again);
  if (!twice || *twice != *once) __builtin_trap();  // not idempotent
}

void serve(const std::string& text, const terminus::language::LoadOptions& options) {
  using namespace terminus;
  lsp::Document d("fuzz.tdl", text, options);
  int lines = 1;
  for (char c : text) lines += c == '\n';
  for (int line : {1, (lines + 1) / 2, lines})
    for (int column : {1, 3, 12}) {
      lsp::hover(d, line, column);
      lsp::signature_help(d, line, column);
    }
  lsp::completion(d, (lines + 1) / 2, 3);  // every block's name: once is enough
  lsp::document_symbols(d);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace terminus;
  language::LoadOptions options;
  options.max_blocks = 5000;             // keep each input fast: limits are tested, not hit hard
  options.max_matrix_elements = 100000;
  options.limits.max_file_bytes = 1 << 16;
  const std::string text(reinterpret_cast<const char*>(data), size);
  format_and_check(text);
  serve(text, options);
  try {
    auto loaded = language::load_diagram_text("fuzz.tdl", text, options);
    auto compiled = compile(std::move(loaded.diagram));
    Vector x, xdot(compiled->state_size());
    compiled->initial_state(x);
    try {
      compiled->evaluate(0.5, x.data(), xdot.data());
    } catch (const SimulationError&) {
    }
    // And as generated code (terminus generate): each block that emits writes its code without
    // a fault of its own; one that cannot is a located DiagramError.
    SimulationSettings settings = loaded.settings;
    settings.solver = "ode4";
    settings.solver_options.step = 1e-3;
    try {
      (void)generate_code(*compiled, settings, "fuzz");
    } catch (const SimulationError&) {
    }
  } catch (const DiagramError&) {
  }
  return 0;
}
