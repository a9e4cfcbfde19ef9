// Helpers shared by tests: compile a diagram from text, run it, read its log.
#pragma once

#include "core/compiled_diagram.hpp"
#include "core/language/front_end.hpp"
#include "core/simulation.hpp"

#include <map>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace terminus::testing {

inline std::unique_ptr<CompiledDiagram> compile_text(const std::string& text, const language::LoadOptions& o = {}) {
  auto loaded = language::load_diagram_text("test.tdl", text, o);
  return compile(std::move(loaded.diagram), loaded.settings.compile);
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

// Compiles a loaded diagram and runs it with its own settings.
inline RunResult run_loaded(language::LoadedDiagram loaded) {
  RunResult r;
  r.compiled = compile(std::move(loaded.diagram), loaded.settings.compile);
  Simulation sim(*r.compiled, loaded.settings);
  r.summary = sim.run();
  r.log = sim.log();
  return r;
}

inline RunResult run_text(const std::string& text, const language::LoadOptions& o = {}) {
  return run_loaded(language::load_diagram_text("test.tdl", text, o));
}

inline std::string source_path(const std::string& relative) { return std::string(TERMINUS_SOURCE_DIR) + "/" + relative; }

// Runs a diagram file with its own settings and the given parameter overrides.
inline RunResult run_file(const std::string& path, std::vector<std::pair<std::string, std::string>> overrides = {}) {
  language::LoadOptions o;
  o.overrides = std::move(overrides);
  return run_loaded(language::load_diagram_file(path, o));
}

// The statistics of the block named `name`, or of the first block of type `name`.
inline std::map<std::string, double> block_statistics(const CompiledDiagram& c, const std::string& name) {
  const Diagram& d = c.diagram();
  int b = d.find(name);
  for (int i = 0; b < 0 && i < d.size(); ++i)
    if (d.block(i).type == name) b = i;
  std::map<std::string, double> out;
  if (b < 0) throw std::runtime_error("no block " + name);
  for (const auto& s : d.block(b).block->statistics()) out[s.name] = s.value;
  return out;
}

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
