// Reproduces section 4 of the paper (Fig. 7-11 and Table 1) from diagrams/puma560_rmp*.tdl:
// the repetitive motion planning of the PUMA560 by the terminal network and by the
// asymptotic networks (rho = 5, 8, 10), each solved exactly and without the dW/dt Y term
// (the variant that reproduces the paper's Table 1). Writes CSV logs, PNG figures (gnuplot)
// and table1.md into a results folder.
//
//   build/reproduce_part2 [DIAGRAMS_DIR] [RESULTS_DIR]     (make demo runs it)
#include "core/compiled_diagram.hpp"
#include "core/language/front_end.hpp"
#include "core/output/atomic_file.hpp"
#include "core/output/csv_writer.hpp"
#include "core/output/gnuplot.hpp"
#include "core/simulation.hpp"
#include "examples/reproduction_support.hpp"

#include <chrono>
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
  std::string label, csv;
  int rho = 0;  // 0: terminal
  bool exact = true;
  Vector deviation;            // theta(6) - theta_star
  double worst_position_after_2s = 0, min_manipulability = INFINITY;
  double wall = 0;
};

const Vector theta_star = (Vector(6) << 0, -M_PI / 4, 0, M_PI / 2, -M_PI / 4, 0).finished();

Network run(const fs::path& diagrams, const fs::path& results, int rho, bool exact) {
  Network n;
  n.rho = rho;
  n.exact = exact;
  n.label = (rho ? "asymptotic, rho = " + std::to_string(rho) : std::string("terminal, kappa = 5")) + (exact ? "" : ", without dW/dt Y");
  language::LoadOptions options;
  options.overrides = {{"with_dM", exact ? "1" : "0"}};
  if (rho) options.overrides.push_back({"rho", std::to_string(rho)});
  auto loaded = language::load_diagram_file((diagrams / (rho ? "puma560_rmp_asymptotic.tdl" : "puma560_rmp.tdl")).string(), options);
  auto compiled = compile(std::move(loaded.diagram));
  SimulationSettings settings = loaded.settings;
  settings.log_step = 1e-3;
  Simulation sim(*compiled, settings);
  RunSummary summary = sim.run();
  if (summary.status != RunStatus::completed) throw std::runtime_error(n.label + ": " + summary.message);
  n.wall = summary.wall_seconds;
  const SimulationLog& log = sim.log();
  const LogChannel& theta = *log.find("theta");
  n.deviation = theta.sample(theta.samples() - 1) - theta_star;
  const LogChannel& error = *log.find("position_error");
  const LogChannel& jacobian = *log.find("jacobian");
  for (Index i = 0; i < error.samples(); ++i) {
    if (log.times[i] >= 2.0) n.worst_position_after_2s = std::max(n.worst_position_after_2s, error.sample(i).cwiseAbs().maxCoeff());
    Matrix j = jacobian.sample(i);
    n.min_manipulability = std::min(n.min_manipulability, std::sqrt((j * j.transpose()).determinant()));
  }
  n.csv = (results / ("rmp_" + std::string(rho ? "rho" + std::to_string(rho) : "terminal") + (exact ? "" : "_without_dW") + ".csv")).string();
  write_csv_file(n.csv, log);
  return n;
}

std::string head(const fs::path& png, const std::string& size) {
  return "set terminal pngcairo size " + size + " font 'Sans,9'\nset output " + gnuplot_quote(png.string()) +
         "\nset datafile separator ','\nset grid\nset key opaque box\n";
}

void figures(const Network& best, const std::vector<Network>& exact, const std::vector<Network>& variant, const fs::path& results) {
  auto c = columns(best.csv);
  const std::string csv = gnuplot_quote(best.csv);
  std::ostringstream g7;
  g7 << head(results / "fig7_end_effector_path.png", "800,640") << "set title 'Fig. 7: end-effector path and the desired triangle (dashed)'\n"
     << "set xlabel 'x (m)'\nset ylabel 'y (m)'\nset zlabel 'z (m)'\nset view 60, 120\n"
     << "splot " << csv << " using " << c["position(1)"] << ":" << c["position(2)"] << ":" << c["position(3)"]
     << " with lines lw 2 title 'end effector', '' using " << c["r_star(1)"] << ":" << c["r_star(2)"] << ":" << c["r_star(3)"]
     << " with lines dt 2 lw 2 lc rgb 'black' title 'desired'\n";
  run_gnuplot(g7.str());
  for (auto [file, signal, title] : std::vector<std::tuple<const char*, const char*, const char*>>{
           {"fig8_joint_angles.png", "theta", "Fig. 8: joint angles (rad)"}, {"fig9_joint_velocities.png", "dtheta", "Fig. 9: joint velocities (rad/s)"}}) {
    std::ostringstream g;
    g << head(results / file, "900,480") << "set title '" << title << "'\nset xlabel 't (s)'\nplot ";
    for (int k = 1; k <= 6; ++k)
      g << (k > 1 ? ", " : "") << csv << " using 1:" << c[std::string(signal) + "(" + std::to_string(k) + ")"] << " with lines lw 2 title '"
        << signal << "_" << k << "'";
    g << "\n";
    run_gnuplot(g.str());
  }
  std::ostringstream g10;
  g10 << head(results / "fig10_position_error.png", "900,480")
      << "set title 'Fig. 10: end-effector position error |r* - f(theta)| per axis (m)'\nset xlabel 't (s)'\nset logscale y\n"
      << "set format y '10^{%L}'\nplot ";
  for (int k = 1; k <= 3; ++k)
    g10 << (k > 1 ? ", " : "") << csv << " using 1:(abs($" << c["position_error(" + std::to_string(k) + ")"] << ")) with lines lw 2 title '"
        << "xyz"[k - 1] << "'";
  g10 << "\n";
  run_gnuplot(g10.str());
  std::ostringstream g11;
  g11 << head(results / "fig11_network_errors.png", "1000,420") << "set multiplot layout 1,2 title 'Fig. 11: J_E = |W Y - v|_2'\n"
      << "set xlabel 't (s)'\nset logscale y\nset format y '10^{%L}'\nset yrange [1e-16:10]\n";
  for (const auto* group : {&exact, &variant}) {
    g11 << "set title '" << (group == &exact ? "exact network" : "without dW/dt Y") << "'\nplot ";
    for (size_t k = 0; k < group->size(); ++k)
      g11 << (k ? ", " : "") << gnuplot_quote((*group)[k].csv) << " using 1:" << columns((*group)[k].csv)["J_E"] << " with lines lw 2 title "
          << gnuplot_quote((*group)[k].rho ? "rho = " + std::to_string((*group)[k].rho) : "terminal");
    g11 << "\n";
  }
  g11 << "unset multiplot\n";
  run_gnuplot(g11.str());
}

std::string sci(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2g", v);
  return buf;
}

}  // namespace

int main(int argc, char** argv) {
  const fs::path diagrams = argc > 1 ? argv[1] : "diagrams";
  const fs::path results = argc > 2 ? argv[2] : "results/part2";
  return run_reproduction([&] {
    const auto start = std::chrono::steady_clock::now();
    fs::create_directories(results);
    std::vector<Network> exact, variant;
    for (bool is_exact : {true, false})
      for (int rho : {5, 8, 10, 0}) (is_exact ? exact : variant).push_back(run(diagrams, results, rho, is_exact));
    figures(exact[3], exact, variant, results);

    // Table 1 of the paper: theta_i(6) - theta_i*(0), rad (rho = 5, 8, 10, terminal kappa = 5)
    const double paper[6][4] = {{-1.2e-3, -5.7e-4, -3.6e-4, 8.6e-6}, {-2.0e-4, -1.0e-4, -5.5e-5, -1.5e-5}, {2.6e-4, 1.3e-4, -8.1e-5, -2.5e-6},
                                {2.1e-4, 6.4e-5, 3.4e-5, 7.0e-6},    {1.0e-4, 2.6e-5, 1.7e-5, 3.4e-5},   {0, 0, 0, 0}};
    std::ostringstream t;
    t << "# Section 4 of the paper, Table 1 reproduced\n\n"
      << "theta_i(6) - theta_i*(0) in rad; ode4, step 1e-4; kappa_s = 4, kappa_v = 10, delta = 0.5.\n"
      << "*Exact*: the network as written, eq. (37). *Without dW/dt Y*: the same network with that term left out,\n"
      << "which reproduces the paper's numbers; *paper*: its Table 1.\n\n"
      << "| joint | exact rho=5 | exact rho=8 | exact rho=10 | exact terminal | without dW rho=5 | rho=8 | rho=10 | terminal "
      << "| paper rho=5 | rho=8 | rho=10 | terminal |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (int i = 0; i < 6; ++i) {
      t << "| " << i + 1;
      for (const auto& n : exact) t << " | " << sci(n.deviation(i));
      for (const auto& n : variant) t << " | " << sci(n.deviation(i));
      for (int k = 0; k < 4; ++k) t << " | " << sci(paper[i][k]);
      t << " |\n";
    }
    t << "| worst";
    for (const auto* group : {&exact, &variant})
      for (const auto& n : *group) t << " | " << sci(n.deviation.cwiseAbs().maxCoeff());
    t << " | 1.2e-03 | 5.7e-04 | 3.6e-04 | 3.4e-05 |\n\n"
      << "Largest end-effector position error on any axis for t >= 2 s (m):";
    for (const auto* group : {&exact, &variant})
      for (const auto& n : *group) t << " " << n.label << ": " << sci(n.worst_position_after_2s) << ";";
    t << "\n\nSmallest manipulability sqrt(det(J J')) along the exact terminal run: " << sci(exact[3].min_manipulability)
      << " (the path stays well inside the workspace).\n";
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    t << "\nEight runs, figures and this table took " << sci(seconds) << " s.\n";
    write_file_atomically((results / "table1.md").string(), [&](std::ostream& o) { o << t.str(); });
    std::fputs(t.str().c_str(), stdout);
    std::printf("\nfigures, CSV and table1.md written to %s\n", results.string().c_str());
  });
}
