// Uses the installed package: a diagram from text (the language and the registered block
// library must both be there), simulated and checked against its exact solution.
#include "core/compiled_diagram.hpp"
#include "core/language/front_end.hpp"
#include "core/simulation.hpp"

#include <cmath>
#include <cstdio>

int main() {
  using namespace terminus;
  auto loaded = language::load_diagram_text("consumer.tdl",
                                            "A = [sin(3*t), cos(3*t); -cos(3*t), sin(3*t)]\n"
                                            "X = integrator(dX, initial = zeros(2, 2))\n"
                                            "E = A*X - eye(2)\n"
                                            "dX = A \\ (-der(A)*X - 5*E)\n"
                                            "log E\nsimulate stop = 2, solver = ode45, rtol = 1e-10, atol = 1e-12\n");
  auto compiled = compile(std::move(loaded.diagram));
  Simulation sim(*compiled, loaded.settings);
  RunSummary r = sim.run();
  // E(t) = E(0) exp(-5 t) with E(0) = -I
  const double e11 = sim.log().channels[0].sample(sim.log().channels[0].samples() - 1)(0, 0);
  const double exact = -std::exp(-10.0);
  std::printf("consumer: %s, E(1,1)(2) = %.12g, exact %.12g\n", to_string(r.status), e11, exact);
  return r.status == RunStatus::completed && std::abs(e11 - exact) < 1e-9 ? 0 : 1;
}
