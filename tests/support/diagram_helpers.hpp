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

// The block named `name`, or the first block of type `name`.
inline const Block& find_block(const CompiledDiagram& c, const std::string& name) {
  const Diagram& d = c.diagram();
  int b = d.find(name);
  for (int i = 0; b < 0 && i < d.size(); ++i)
    if (d.block(i).type == name) b = i;
  if (b < 0) throw std::runtime_error("no block " + name);
  return *d.block(b).block;
}

// The statistics of that block.
inline std::map<std::string, double> block_statistics(const CompiledDiagram& c, const std::string& name) {
  std::map<std::string, double> out;
  for (const auto& s : find_block(c, name).statistics()) out[s.name] = s.value;
  return out;
}

// What that block chose and why (Block::remarks).
inline std::vector<std::string> block_remarks(const CompiledDiagram& c, const std::string& name) { return find_block(c, name).remarks(); }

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
