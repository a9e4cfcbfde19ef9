// Helpers shared by tests: compile a diagram from text, run it, read its log.
#pragma once

#include "core/compiled_diagram.hpp"
#include "core/language/front_end.hpp"
#include "core/simulation.hpp"

#include <string>

namespace terminus::testing {

inline std::unique_ptr<CompiledDiagram> compile_text(const std::string& text, const language::LoadOptions& o = {}) {
  return compile(language::load_diagram_text("test.tdl", text, o).diagram);
}

// The DiagramError a text produces, formatted; "" if it compiles.
inline std::string compile_error(const std::string& text) {
  try {
    compile_text(text);
  } catch (const DiagramError& e) {
    return e.format();
  }
  return "";
}

struct RunResult {
  std::unique_ptr<CompiledDiagram> compiled;
  RunSummary summary;
  SimulationLog log;
};

inline RunResult run_text(const std::string& text, const language::LoadOptions& o = {}) {
  auto loaded = language::load_diagram_text("test.tdl", text, o);
  RunResult r;
  r.compiled = compile(std::move(loaded.diagram));
  Simulation sim(*r.compiled, loaded.settings);
  r.summary = sim.run();
  r.log = sim.log();
  return r;
}

inline std::string source_path(const std::string& relative) { return std::string(TERMINUS_SOURCE_DIR) + "/" + relative; }

}  // namespace terminus::testing
