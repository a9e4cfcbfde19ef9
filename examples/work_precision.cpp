// Work-precision of the seed's inverse network (figure 2, section 3.1): max J_E on [1, 10]
// against derivative evaluations for ode4 (step), ode45 and radau5 (tolerance) and
// radau5_fixed (step). Writes work_precision.csv, work_precision.md and, through gnuplot,
// work_precision.png into the output folder.
//   usage: work_precision DIAGRAM_FOLDER OUTPUT_FOLDER
#include "core/compiled_diagram.hpp"
#include "core/language/front_end.hpp"
#include "core/output/gnuplot.hpp"
#include "core/simulation.hpp"
#include "examples/reproduction_support.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

using namespace terminus;

namespace {

struct Case {
  std::string solver;
  double step = 0, rtol = 0;  // step for fixed-step solvers, rtol (atol = rtol / 100) for adaptive ones
};

struct Point {
  Case c;
  long evaluations = 0, jacobians = 0;
  double worst = 0, wall = 0;
  std::string status;
};

Point run_case(const std::string& diagram, const Case& c) {
  auto loaded = language::load_diagram_file(diagram);
  auto compiled = compile(std::move(loaded.diagram));
  SimulationSettings s = loaded.settings;
  s.solver = c.solver;
  if (c.step > 0) s.solver_options.step = c.step;
  if (c.rtol > 0) {
    s.solver_options.rtol = c.rtol;
    s.solver_options.atol = c.rtol / 100;
  }
  if (c.solver == "radau5_fixed") {
    s.solver_options.rtol = 1e-12;
    s.solver_options.atol = 1e-14;
  }
  s.log_step = 0;  // J_E at every step the solver takes
  s.solver_options.max_steps = 20'000'000;
  Simulation sim(*compiled, s);
  RunSummary r = sim.run();
  Point p{c, r.stats.derivative_evaluations, r.stats.jacobian_evaluations, 0, r.wall_seconds, to_string(r.status)};
  const LogChannel& j = *sim.log().find("J_E");
  for (size_t i = 0; i < sim.log().times.size(); ++i)
    if (sim.log().times[i] >= 1.0) p.worst = std::max(p.worst, j.values[i]);
  return p;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s DIAGRAM_FOLDER OUTPUT_FOLDER\n", argv[0]);
    return exit_bad_input;
  }
  return run_reproduction([&] {
    const std::string diagram = std::string(argv[1]) + "/inverse_terminal.tdl";
    const std::filesystem::path out = argv[2];
    std::filesystem::create_directories(out);
    std::vector<Case> cases;
    for (double h : {1e-3, 3e-4, 1e-4, 3e-5, 1e-5}) cases.push_back({"ode4", h, 0});
    for (double tol : {1e-4, 1e-6, 1e-8, 1e-10}) cases.push_back({"ode45", 0, tol});
    for (double tol : {1e-4, 1e-5, 1e-6, 1e-7, 1e-8}) cases.push_back({"radau5", 0, tol});
    for (double h : {0.1, 0.05, 0.02}) cases.push_back({"radau5_fixed", h, 0});

    std::ofstream csv(out / "work_precision.csv"), md(out / "work_precision.md");
    csv << "solver,step,rtol,derivative_evaluations,jacobians,max_J_E,wall_s,status\n";
    md << "| solver | step | rtol | derivative evaluations | Jacobians | max J_E on [1, 10] | wall s |\n|---|---|---|---|---|---|---|\n";
    for (const Case& c : cases) {
      Point p = run_case(diagram, c);
      char line[256];
      std::snprintf(line, sizeof line, "%s,%g,%g,%ld,%ld,%.3e,%.4f,%s\n", c.solver.c_str(), c.step, c.rtol, p.evaluations, p.jacobians,
                    p.worst, p.wall, p.status.c_str());
      csv << line;
      char step[32] = "", rtol[32] = "";
      if (c.step > 0) std::snprintf(step, sizeof step, "%g", c.step);
      if (c.rtol > 0) std::snprintf(rtol, sizeof rtol, "%g", c.rtol);
      std::snprintf(line, sizeof line, "| %s | %s | %s | %ld | %ld | %.2e | %.3f |\n", c.solver.c_str(), step, rtol, p.evaluations,
                    p.jacobians, p.worst, p.wall);
      md << line;
      std::printf("%s", line);
    }
    csv.close();
    const std::string data = (out / "work_precision.csv").string();
    std::ostringstream g;
    g << "set terminal pngcairo size 900,600\nset output " << gnuplot_quote((out / "work_precision.png").string())
      << "\nset datafile separator ','\nset logscale xy\nset format x '10^{%L}'\nset format y '10^{%L}'\n"
      << "set xlabel 'derivative evaluations'\nset ylabel 'max J_E on [1, 10]'\nset grid\nset key top right\n"
      << "set title 'Inverse network of figure 2 (kappa = 5, delta = 0.5): work against precision'\n"
      << "plot for [s in 'ode4 ode45 radau5 radau5_fixed'] " << gnuplot_quote(data)
      << " using (strcol(1) eq s ? $4 : NaN):6 with linespoints lw 2 pt 7 title s noenhanced\n";
    run_gnuplot(g.str());
  });
}
