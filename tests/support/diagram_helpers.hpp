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

// Evaluates a diagram once at time t, from its initial state, and returns a logged
// signal as a dense matrix.
inline Matrix evaluate_logged(const std::string& text, const std::string& name, double t = 0.7,
                              const language::LoadOptions& o = {}) {
  auto c = compile(language::load_diagram_text("test.tdl", text, o).diagram);
  Vector x, xdot(c->state_size());
  c->initial_state(x);
  c->evaluate(t, x.data(), xdot.data());
  for (const auto& l : c->diagram().logs())
    if (l.name == name) return c->signal(l.signal).to_dense();
  throw std::runtime_error("no logged signal " + name);
}

}  // namespace terminus::testing
