// After compilation, evaluating the diagram allocates nothing: this program counts heap
// allocations (tests/support/allocation_counter.hpp) while the networks are evaluated.
#include "core/compiled_diagram.hpp"
#include "core/language/front_end.hpp"
#include "core/solvers/solver.hpp"
#include "tests/support/allocation_counter.hpp"

#include <gtest/gtest.h>

#include <filesystem>

using namespace terminus;

namespace {

std::unique_ptr<CompiledDiagram> figure2() {
  return compile(language::load_diagram_file(std::string(TERMINUS_SOURCE_DIR) + "/diagrams/inverse_terminal.tdl").diagram);
}

TEST(Allocation, CountingWorks) {
  EXPECT_GT(allocations_during([] { std::make_unique<int>(3).reset(); }), 0);
  // A temporary matrix: its storage comes from malloc.
  Matrix a = Matrix::Random(4, 4), b = Matrix::Random(4, 4);
  double trace = 0;
  const long seen = allocations_during([&] { trace = (a * b + a).eval().trace(); });
  if (counts_malloc) EXPECT_GT(seen, 0) << trace;
}

TEST(Allocation, DiagramEvaluationAllocatesNothing) {
  auto c = figure2();
  Vector x, xdot(c->state_size());
  c->initial_state(x);
  x.setConstant(0.3);
  c->evaluate(0.0, x.data(), xdot.data());  // the first evaluation may settle lazy state
  long n = allocations_during([&] {
    for (int i = 1; i <= 1000; ++i) c->evaluate(1e-3 * i, x.data(), xdot.data());
  });
  EXPECT_EQ(n, 0);
  EXPECT_TRUE(xdot.allFinite());
}

// Every network of diagrams/ (the paper's inverses, left and right pseudo-inverses, the
// robot), and a large state's x' = -x, whose gain reads the integrator's output as a view.
TEST(Allocation, EveryNetworkEvaluatesWithoutAllocating) {
  std::vector<std::pair<std::string, std::unique_ptr<CompiledDiagram>>> networks;
  for (const auto& entry : std::filesystem::directory_iterator(std::string(TERMINUS_SOURCE_DIR) + "/diagrams"))
    if (entry.path().extension() == ".tdl")
      networks.emplace_back(entry.path().filename().string(), compile(language::load_diagram_file(entry.path().string()).diagram));
  networks.emplace_back("x' = -x", compile(language::load_diagram_text("large.tdl", "x = integrator(-x, initial = ones(1000, 1))\nlog x\n").diagram));
  ASSERT_GE(networks.size(), 9u);
  for (auto& [name, c] : networks) {
    Vector x, xdot(c->state_size());
    c->initial_state(x);
    c->evaluate(0.0, x.data(), xdot.data());
    const long n = allocations_during([&] {
      for (int i = 1; i <= 100; ++i) c->evaluate(1e-3 * i, x.data(), xdot.data());
    });
    EXPECT_EQ(n, 0) << name;
    EXPECT_TRUE(xdot.allFinite()) << name;
  }
}

class DiagramSystem : public OdeSystem {
 public:
  explicit DiagramSystem(CompiledDiagram& c) : c_(c) {}
  void derivatives(double t, const Vector& x, Vector& xdot) override { c_.evaluate(t, x.data(), xdot.data()); }
  CompiledDiagram& c_;
};

TEST(Allocation, FixedAndAdaptiveStepsAllocateNothing) {
  auto c = figure2();
  DiagramSystem f(*c);
  Vector x0;
  c->initial_state(x0);
  for (const char* name : {"ode4", "ode45"}) {
    SolverOptions o;
    o.step = 1e-3;
    auto s = make_solver(name, o);
    s->start(f, 0.0, x0, 1.0);
    s->step();
    long n = allocations_during([&] {
      for (int i = 0; i < 50 && !s->done(); ++i) s->step();
    });
    EXPECT_EQ(n, 0) << name;
  }
}

}  // namespace
