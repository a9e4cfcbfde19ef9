// Reproduces section 3 of the paper (Fig. 3-6 and the settling-time comparison) from
// the diagram files: runs the terminal and the asymptotic networks (rho = 5, 8, 10)
// for the inverse, the left and the right pseudo-inverse, and writes into a results
// folder the logged signals (CSV), the figures (PNG, through gnuplot) and table.md.
//
//   build/reproduce_part1 [DIAGRAMS_DIR] [RESULTS_DIR]     (make demo runs it)
#include "blocks/settling_time.hpp"
#include "core/compiled_diagram.hpp"
#include "core/language/front_end.hpp"
#include "core/output/atomic_file.hpp"
#include "core/output/csv_writer.hpp"
#include "core/output/gnuplot.hpp"
#include "core/output/plot.hpp"
#include "core/simulation.hpp"
#include "examples/reproduction_support.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

using namespace terminus;
namespace fs = std::filesystem;

namespace {

struct Network {
  std::string problem;  // "inverse", "left_inverse", "right_inverse"
  std::string kind;     // "terminal" or "rho = 5"
  std::string file, csv;
  double measured = NAN, predicted = NAN, wall = 0;
  std::map<double, double> j_at;  // J_E at the table's times
  long evaluations = 0;
};

const double table_times[] = {0.5, 0.6, 1, 2, 10};

Network run(const fs::path& diagrams, const fs::path& results, const std::string& problem, int rho) {
  Network n;
  n.problem = problem;
  n.kind = rho ? "asymptotic, rho = " + std::to_string(rho) : "terminal, kappa = 5, delta = 0.5";
  n.file = (diagrams / (problem + (rho ? "_asymptotic.tdl" : "_terminal.tdl"))).string();
  language::LoadOptions options;
  if (rho) options.overrides = {{"rho", std::to_string(rho)}};
  auto loaded = language::load_diagram_file(n.file, options);
  auto compiled = compile(std::move(loaded.diagram));
  SimulationSettings settings = loaded.settings;
  settings.log_step = 1e-3;  // a multiple of the step: costs nothing, keeps the CSV small
  Simulation sim(*compiled, settings);
  RunSummary summary = sim.run();
  if (summary.status != RunStatus::completed) throw std::runtime_error(n.file + ": " + summary.message);
  n.wall = summary.wall_seconds;
  n.evaluations = summary.stats.derivative_evaluations;
  const Diagram& d = compiled->diagram();
  for (int b = 0; b < d.size(); ++b)
    if (d.block(b).type == "error_monitor")
      for (const auto& s : d.block(b).block->statistics()) {
        if (s.name == settling_statistics::measured) n.measured = s.value;
        if (s.name == settling_statistics::time_to_zero && !rho) n.predicted = s.value;  // eq. (18)
      }
  const SimulationLog& log = sim.log();
  const LogChannel& j = *log.find("J_E");
  for (double t : table_times)
    for (size_t i = 0; i < log.times.size(); ++i)
      if (std::abs(log.times[i] - t) < 1e-9) n.j_at[t] = j.values[i];
  n.csv = (results / (problem + (rho ? "_rho" + std::to_string(rho) : "_terminal") + ".csv")).string();
  write_csv_file(n.csv, log);
  return n;
}

// Fig. 3 / Fig. 5: every element of X(t) (solid) beside the true (pseudo-)inverse (dashed).
void plot_solution(const Network& n, int rows, int cols, const fs::path& png, const std::string& title) {
  auto c = columns(n.csv);
  std::ostringstream g;
  g << "set terminal pngcairo size " << 360 * cols << "," << 280 * rows << " font 'Sans,9'\n"
    << "set output " << gnuplot_quote(png.string()) << "\nset datafile separator ','\n"
    << "set multiplot layout " << rows << "," << cols << " title " << gnuplot_quote(title) << "\n"
    << "set xrange [0:10]\nset xlabel 't (s)'\nset grid\nset key opaque box\n";
  for (int i = 1; i <= rows; ++i)
    for (int j = 1; j <= cols; ++j) {
      const std::string e = "(" + std::to_string(i) + "," + std::to_string(j) + ")";
      g << "set title 'X" << e << "'\nplot " << gnuplot_quote(n.csv) << " using 1:" << c["X" + e]
        << " with lines lw 2 title 'computed', '' using 1:" << c["X_true" + e] << " with lines dt 2 lw 2 lc rgb 'black' title 'true'\n";
    }
  g << "unset multiplot\n";
  run_gnuplot(g.str());
}

// Fig. 4 / Fig. 6: J_E(t) = |E(t)|_F of the terminal and the asymptotic networks on one log
// axis, the field's figure, drawn as `terminus plot a.csv b.csv ... --signal J_E --logy` draws it.
void plot_errors(const std::vector<Network>& nets, const fs::path& png, const std::string& title) {
  std::vector<std::string> runs;
  for (const Network& n : nets) runs.push_back(n.csv);
  PlotOptions options;
  options.log_y = true;
  options.title = title;
  options.panel_height = 420;
  plot_runs(runs, "J_E", png.string(), options);
}

std::string number(double v, const char* format = "%.3g") {
  if (std::isnan(v)) return "—";
  char buf[32];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

}  // namespace

int main(int argc, char** argv) {
  const fs::path diagrams = argc > 1 ? argv[1] : "diagrams";
  const fs::path results = argc > 2 ? argv[2] : "results/part1";
  return run_reproduction([&] {
    fs::create_directories(results);
    std::map<std::string, std::vector<Network>> by_problem;
    for (const char* problem : {"inverse", "left_inverse", "right_inverse"})
      for (int rho : {0, 5, 8, 10}) by_problem[problem].push_back(run(diagrams, results, problem, rho));

    plot_solution(by_problem["inverse"][0], 2, 2, results / "fig3_inverse.png", "Fig. 3: X(t) of the terminal network and A^{-1}(t) (dashed)");
    plot_errors(by_problem["inverse"], results / "fig4_inverse_errors.png", "Fig. 4: errors of matrix inversion");
    plot_solution(by_problem["left_inverse"][0], 2, 3, results / "fig5_left_inverse.png", "Fig. 5: X(t) of the terminal network and A^+(t) (dashed)");
    plot_errors(by_problem["left_inverse"], results / "fig6_left_inverse_errors.png", "Fig. 6: errors of the left pseudo-inverse");
    plot_errors(by_problem["right_inverse"], results / "right_inverse_errors.png", "Right pseudo-inverse, eq. (28): errors");

    std::ostringstream table;
    table << "# Section 3 of the paper, reproduced\n\n"
          << "ode4, step 1e-4, t in [0, 10]; the settling time is when |E|_F last falls below 1e-6, and eq. (18) uses |e(0)| = 1.\n"
          << "The paper's t_s = 0.609 s.\n\n"
          << "| problem | network | settling time (s) | eq. (18) (s) | J_E(0.5) | J_E(0.6) | J_E(1) | J_E(2) | J_E(10) |\n"
          << "|---|---|---|---|---|---|---|---|---|\n";
    for (const char* problem : {"inverse", "left_inverse", "right_inverse"})
      for (const Network& n : by_problem[problem]) {
        table << "| " << problem << " | " << n.kind << " | " << number(n.measured, "%.4f") << " | " << number(n.predicted, "%.4f");
        for (double t : table_times) table << " | " << number(n.j_at.count(t) ? n.j_at.at(t) : NAN);
        table << " |\n";
      }
    write_file_atomically((results / "table.md").string(), [&](std::ostream& o) { o << table.str(); });
    std::fputs(table.str().c_str(), stdout);
    std::printf("\nfigures, CSV and table.md written to %s\n", results.string().c_str());
  });
}
