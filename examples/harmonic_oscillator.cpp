// A harmonic oscillator x'' = -w^2 x built through the C++ builder API, simulated with
// ode45, and checked against the exact solution x = cos(w t), v = -w sin(w t).
#include "core/compiled_diagram.hpp"
#include "core/simulation.hpp"

#include <cmath>
#include <cstdio>

int main() {
  using namespace terminus;
  const double w = 2.0;

  Diagram d;
  int x = d.add("integrator", "x", {{"initial", Matrix::Constant(1, 1, 1.0)}});
  int v = d.add("integrator", "v", {{"initial", Matrix::Constant(1, 1, 0.0)}});
  int a = d.add("gain", "a", {{"k", Matrix::Constant(1, 1, -w * w)}});
  d.connect(d.output(v), d.input(x, "u"));
  d.connect(d.output(a), d.input(v, "u"));
  d.connect(d.output(x), d.input(a, "u"));
  d.log("x", d.output(x));
  d.log("v", d.output(v));
  d.log("dx", der(d.output(x)));  // der(x) through the integrator is v, exactly

  auto compiled = compile(std::move(d));
  SimulationSettings settings;
  settings.stop = 10;
  settings.solver = "ode45";
  settings.solver_options.rtol = 1e-9;
  settings.solver_options.atol = 1e-12;
  settings.log_step = 0.1;
  Simulation sim(*compiled, settings);
  RunSummary summary = sim.run();
  if (summary.status != RunStatus::completed) {
    std::fprintf(stderr, "run failed: %s\n", summary.message.c_str());
    return 1;
  }

  const SimulationLog& log = sim.log();
  double worst = 0, worst_der = 0;
  for (size_t i = 0; i < log.times.size(); ++i) {
    const double t = log.times[i];
    worst = std::max(worst, std::abs(log.find("x")->values[i] - std::cos(w * t)));
    worst = std::max(worst, std::abs(log.find("v")->values[i] + w * std::sin(w * t)));
    worst_der = std::max(worst_der, std::abs(log.find("dx")->values[i] - log.find("v")->values[i]));
  }
  std::printf("harmonic oscillator, ode45, rtol 1e-9: %zu samples, %ld steps, %ld evaluations\n", log.times.size(),
              summary.stats.steps, summary.stats.derivative_evaluations);
  std::printf("max |error| against cos/sin: %.3g; max |der(x) - v|: %.3g\n", worst, worst_der);
  const bool ok = worst < 1e-7 && worst_der == 0.0 && log.times.size() == 101;
  std::puts(ok ? "ok" : "FAILED");
  return ok ? 0 : 1;
}
