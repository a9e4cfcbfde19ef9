// The terminus command: run, check, graph and blocks.
#include "core/compiled_diagram.hpp"
#include "core/describe.hpp"
#include "core/error.hpp"
#include "core/language/front_end.hpp"
#include "core/output/csv_writer.hpp"
#include "core/output/json_summary.hpp"
#include "core/registry.hpp"
#include "core/simulation.hpp"

#include <CLI/CLI.hpp>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>

namespace terminus {
namespace {

std::atomic<bool> interrupted{false};
extern "C" void on_signal(int) { interrupted.store(true); }

struct DiagramOptions {
  std::string file;
  std::vector<std::string> sets;
};

struct RunOptions {
  std::optional<double> start, stop, step, rtol, atol, max_step, initial_step, log_step;
  std::optional<std::string> solver;
  std::string out;
  bool json = false;
  bool quiet = false;
};

// A usage error: printed as "error: ..." with exit code 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

language::LoadOptions load_options(const DiagramOptions& o) {
  language::LoadOptions options;
  for (const auto& s : o.sets) {
    auto eq = s.find('=');
    if (eq == std::string::npos || eq == 0) throw UsageError("--set " + s + ": expected NAME=VALUE");
    options.overrides.push_back({s.substr(0, eq), s.substr(eq + 1)});
  }
  return options;
}

std::unique_ptr<CompiledDiagram> load_and_compile(const DiagramOptions& o, language::LoadedDiagram* loaded_out = nullptr) {
  language::LoadedDiagram loaded = language::load_diagram_file(o.file, load_options(o));
  if (loaded_out) {
    loaded_out->settings = loaded.settings;
    loaded_out->settings_given = loaded.settings_given;
    loaded_out->params = loaded.params;
  }
  return compile(std::move(loaded.diagram));
}

void print_summary(const std::string& file, const SimulationSettings& s, const RunSummary& r, const SimulationLog& log) {
  const bool adaptive = s.solver == "ode23" || s.solver == "ode45";
  char head[256];
  if (adaptive)
    std::snprintf(head, sizeof head, "%s: %s, t = %g to %g, %s (rtol %g, atol %g)", file.c_str(), to_string(r.status), s.start,
                  r.end_time, s.solver.c_str(), s.solver_options.rtol, s.solver_options.atol);
  else
    std::snprintf(head, sizeof head, "%s: %s, t = %g to %g, %s (step %g)", file.c_str(), to_string(r.status), s.start, r.end_time,
                  s.solver.c_str(), s.solver_options.step);
  std::printf("%s\n", head);
  std::printf("  %ld steps, %ld rejected, %ld derivative evaluations, %ld output evaluations, %.3f s\n", r.stats.steps,
              r.stats.rejected_steps, r.stats.derivative_evaluations, r.output_evaluations, r.wall_seconds);
  for (const auto& c : log.channels) {
    if (c.samples() == 0) continue;
    Matrix last = c.sample(c.samples() - 1);
    std::printf("  %-12s %-8s final norm %.6g", c.name.c_str(), c.shape.str().c_str(), last.norm());
    if (last.size() <= 4) {
      std::printf("  [");
      for (Index i = 0; i < last.size(); ++i) std::printf("%s%.6g", i ? ", " : "", last(i));
      std::printf("]");
    }
    std::printf("\n");
  }
}

int run(const DiagramOptions& d, const RunOptions& o) {
  language::LoadedDiagram loaded;
  auto compiled = load_and_compile(d, &loaded);
  SimulationSettings s = loaded.settings;
  if (o.start) s.start = *o.start;
  if (o.stop) s.stop = *o.stop;
  if (o.solver) s.solver = *o.solver;
  if (o.step) s.solver_options.step = *o.step;
  if (o.rtol) s.solver_options.rtol = *o.rtol;
  if (o.atol) s.solver_options.atol = *o.atol;
  if (o.max_step) s.solver_options.max_step = *o.max_step;
  if (o.initial_step) s.solver_options.initial_step = *o.initial_step;
  if (o.log_step) s.log_step = *o.log_step;
  try {
    validate(s);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  if (!o.out.empty()) {
    std::string ext = std::filesystem::path(o.out).extension().string();
    if (ext != ".csv") throw UsageError("--out " + o.out + ": the output format is chosen by the extension; supported: .csv");
  }

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  Simulation sim(*compiled, s);
  RunSummary r = sim.run(&interrupted);
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);

  // Outputs are written in every case: a failed or interrupted run keeps what it computed.
  if (!o.out.empty()) write_csv_file(o.out, sim.log());
  if (o.json)
    std::cout << run_summary_json(d.file, s, r, sim.log(), compiled.get()).dump(2) << "\n";
  else if (!o.quiet)
    print_summary(d.file, s, r, sim.log());
  if (r.status != RunStatus::completed) {
    std::fprintf(stderr, "error: %s\n", r.message.c_str());
    return exit_simulation_failed;
  }
  return exit_success;
}

int check(const DiagramOptions& d) {
  auto compiled = load_and_compile(d);
  std::printf("%s: ", d.file.c_str());
  std::fputs(describe_evaluation(*compiled).c_str(), stdout);
  return exit_success;
}

int graph(const DiagramOptions& d) {
  auto compiled = load_and_compile(d);
  std::fputs(graphviz(*compiled).c_str(), stdout);
  return exit_success;
}

int blocks(const std::string& name) {
  const BlockRegistry& r = BlockRegistry::instance();
  if (!name.empty()) {
    if (!r.has(name)) {
      std::string hint = closest_match(name, r.names());
      throw UsageError("unknown block '" + name + "'" + (hint.empty() ? "" : "; did you mean '" + hint + "'?"));
    }
    std::fputs(r.doc(name).format().c_str(), stdout);
    return exit_success;
  }
  std::map<std::string, std::vector<std::string>> families;
  int width = 0;
  for (const auto& n : r.names()) {
    families[r.doc(n).family].push_back(n);
    width = std::max(width, static_cast<int>(n.size()));
  }
  for (const auto& [family, names] : families) {
    std::printf("%s:\n", family.c_str());
    for (const auto& n : names) std::printf("  %-*s  %s\n", width, n.c_str(), r.doc(n).summary.c_str());
  }
  std::printf("\n'terminus blocks NAME' shows a block's ports, parameters and derivative rule.\n");
  return exit_success;
}

void add_diagram_options(CLI::App* app, DiagramOptions& d) {
  app->add_option("file", d.file, "diagram file (.tdl)")->required();
  app->add_option("--set", d.sets, "override a diagram parameter: NAME=VALUE (repeatable)");
}

}  // namespace
}  // namespace terminus

int main(int argc, char** argv) {
  using namespace terminus;
  CLI::App app{"terminus: a block-diagram engine for time-varying neurodynamics"};
  app.require_subcommand(1);
  DiagramOptions diagram;
  RunOptions run_options;
  std::string block_name;

  CLI::App* run_cmd = app.add_subcommand("run", "simulate a diagram and print a summary");
  add_diagram_options(run_cmd, diagram);
  run_cmd->add_option("--start", run_options.start, "start time (default 0, or the file's simulate start)");
  run_cmd->add_option("--stop", run_options.stop, "stop time");
  std::string solver_list;
  for (const auto& n : solver_names()) solver_list += (solver_list.empty() ? "" : ", ") + n;
  run_cmd->add_option("--solver", run_options.solver, "solver: " + solver_list);
  run_cmd->add_option("--step", run_options.step, "step of fixed-step solvers");
  run_cmd->add_option("--rtol", run_options.rtol, "relative tolerance of adaptive solvers (default 1e-3)");
  run_cmd->add_option("--atol", run_options.atol, "absolute tolerance of adaptive solvers (default 1e-6)");
  run_cmd->add_option("--max-step", run_options.max_step, "largest step of adaptive solvers");
  run_cmd->add_option("--initial-step", run_options.initial_step, "first step of adaptive solvers");
  run_cmd->add_option("--log-step", run_options.log_step, "log on a grid of this spacing (default: every step)");
  run_cmd->add_option("--out", run_options.out, "write the logged signals: FILE.csv");
  run_cmd->add_flag("--json", run_options.json, "print a JSON summary instead of text");
  run_cmd->add_flag("--quiet,-q", run_options.quiet, "print nothing but errors");

  CLI::App* check_cmd = app.add_subcommand("check", "compile a diagram and print its blocks in evaluation order");
  add_diagram_options(check_cmd, diagram);
  CLI::App* graph_cmd = app.add_subcommand("graph", "print the compiled diagram as Graphviz dot");
  add_diagram_options(graph_cmd, diagram);
  CLI::App* blocks_cmd = app.add_subcommand("blocks", "list the block library, or document one block");
  blocks_cmd->add_option("name", block_name, "a block type");

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return exit_bad_input;
  }

  try {
    if (*run_cmd) return run(diagram, run_options);
    if (*check_cmd) return check(diagram);
    if (*graph_cmd) return graph(diagram);
    if (*blocks_cmd) return blocks(block_name);
  } catch (const DiagramError& e) {
    std::fputs(e.format().c_str(), stderr);
    return exit_bad_input;
  } catch (const UsageError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return exit_bad_input;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return exit_simulation_failed;
  }
  return exit_bad_input;
}
