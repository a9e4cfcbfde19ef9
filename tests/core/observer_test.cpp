// What is logged changes nothing: for every registered solver, the accepted steps and the
// state at the stop time are bitwise the same whether every step is logged, or a grid of
// 0.01 or 0.37 (points inside steps, from the dense output), on the seed's terminal network
// (square-root coordinates and an exact Jacobian under radau5).
#include "core/simulation.hpp"
#include "core/language/front_end.hpp"
#include "tests/support/diagram_helpers.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <vector>

using namespace terminus;
using namespace terminus::testing;

namespace {

struct Steps {
  std::vector<double> times;
  Matrix final_x;
  long logged = 0;
};

Steps run_logging(const std::string& solver, double log_step) {
  auto loaded = language::load_diagram_file(source_path("diagrams/inverse_terminal.tdl"));
  loaded.settings.solver = solver;
  loaded.settings.stop = 1;
  loaded.settings.solver_options.step = 1e-3;
  loaded.settings.solver_options.rtol = 1e-6;
  loaded.settings.solver_options.atol = 1e-8;
  loaded.settings.log_step = log_step;
  auto compiled = compile(std::move(loaded.diagram));
  Simulation sim(*compiled, loaded.settings);
  Steps s;
  const RunSummary r = sim.run(nullptr, [&](double t) { s.times.push_back(t); });
  EXPECT_EQ(r.status, RunStatus::completed) << solver << ": " << r.message;
  const LogChannel& x = *sim.log().find("X");
  s.final_x = x.sample(x.samples() - 1);
  s.logged = static_cast<long>(sim.log().times.size());
  EXPECT_EQ(sim.log().times.back(), 1.0) << solver;
  return s;
}

bool bitwise_equal(const Matrix& a, const Matrix& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() && std::memcmp(a.data(), b.data(), sizeof(double) * a.size()) == 0;
}

TEST(Observers, StepsAndStatesAreTheSameWhateverIsLoggedForEverySolver) {
  for (const std::string& solver : solver_names()) {
    const Steps every = run_logging(solver, 0);
    ASSERT_FALSE(every.times.empty()) << solver;
    for (double grid : {0.01, 0.37}) {
      const Steps logged = run_logging(solver, grid);
      EXPECT_EQ(logged.times, every.times) << solver << " with log_step " << grid;
      EXPECT_TRUE(bitwise_equal(logged.final_x, every.final_x)) << solver << " with log_step " << grid;
      EXPECT_EQ(logged.logged, grid == 0.01 ? 101 : 4) << solver;  // 0, 0.37, 0.74 and the stop time
    }
  }
}

}  // namespace
