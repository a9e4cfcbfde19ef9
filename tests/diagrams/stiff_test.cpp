// The stiff test problems of examples/stiff/ as diagrams, under radau5 at rtol 1e-7, against
// the Test Set for IVP Solvers' reference solutions (Mazzia & Magherini): each completes, to
// at least the digits given (a little below what it reaches; BENCHMARKS.md has the table beside
// scipy's Radau), with at most half as many Jacobians as steps.
#include "core/language/front_end.hpp"
#include "tests/support/diagram_helpers.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

using namespace terminus;
using namespace terminus::testing;

namespace {

struct Problem {
  std::string file;
  double atol;
  std::vector<double> reference;
  double digits;
};

// -log10 of the largest relative error over the components whose reference exceeds atol.
double correct_digits(const Matrix& y, const Problem& p) {
  double worst = 0;
  for (size_t i = 0; i < p.reference.size(); ++i)
    if (std::abs(p.reference[i]) > p.atol) worst = std::max(worst, std::abs(y(static_cast<Index>(i), 0) - p.reference[i]) / std::abs(p.reference[i]));
  return -std::log10(worst);
}

TEST(StiffTestSet, EveryProblemCompletesToItsDigitsWithFewJacobians) {
  const std::vector<Problem> problems{
      {"rober.tdl", 1e-11, {0.2083340149701255e-07, 0.8333360770334713e-13, 0.9999999791665050}, 4},
      {"vdpol.tdl", 1e-7, {0.1706167732170483e+01, -0.8928097010247975e+00}, 7.5},
      {"orego.tdl", 1e-7, {0.1000814870318523e+01, 0.1228178521549917e+04, 0.1320554942846706e+03}, 6.5},
      {"hires.tdl", 1e-11,
       {0.7371312573325668e-3, 0.1442485726316185e-3, 0.5888729740967575e-4, 0.1175651343283149e-2, 0.2386356198831331e-2,
        0.6238968252742796e-2, 0.2849998395185769e-2, 0.2850001604814231e-2},
       6},
      {"e5.tdl", 1.11e-24, {0.1152903278711829e-290, 0.8867655517642120e-22, 0.8854814626268838e-22, 0.0}, 2.5},
      {"pollu.tdl", 1e-7,
       {0.5646255480022769e-01, 0.1342484130422339e+00, 0.4139734331099427e-08, 0.5523140207484359e-02, 0.2018977262302196e-06,
        0.1464541863493966e-06, 0.7784249118997964e-01, 0.3245075353396018e+00, 0.7494013383880406e-02, 0.1622293157301561e-07,
        0.1135863833257075e-07, 0.2230505975721359e-02, 0.2087162882798630e-03, 0.1396921016840158e-04, 0.8964884856898295e-02,
        0.4352846369330103e-17, 0.6899219696263405e-02, 0.1007803037365946e-03, 0.1772146513969984e-05, 0.5682943292316392e-04},
       3.4},
      // an index-1 DAE: five differential equations and one `algebraic`
      {"akzo.tdl", 1e-7,
       {0.1150794920661702e0, 0.1203831471567715e-2, 0.1611562887407974e0, 0.3656156421249283e-3, 0.1708010885264404e-1,
        0.4873531310307455e-2},
       6},
  };
  for (const Problem& p : problems) {
    auto loaded = language::load_diagram_file(source_path("examples/stiff/" + p.file));
    loaded.settings.solver_options.rtol = 1e-7;
    loaded.settings.solver_options.atol = p.atol;
    const RunResult r = run_loaded(std::move(loaded));
    ASSERT_EQ(r.summary.status, RunStatus::completed) << p.file << ": " << r.summary.message;
    const LogChannel& y = *r.log.find("y");
    const double digits = correct_digits(y.sample(y.samples() - 1), p);
    std::printf("%s: %.2f correct digits, %ld steps, %ld evaluations, %ld Jacobians\n", p.file.c_str(), digits, r.summary.stats.steps,
                r.summary.stats.derivative_evaluations, r.summary.stats.jacobian_evaluations);
    EXPECT_GE(digits, p.digits) << p.file;
    EXPECT_LE(2 * r.summary.stats.jacobian_evaluations, r.summary.stats.steps) << p.file;
  }
}

}  // namespace
