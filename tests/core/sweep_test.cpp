// The sweep alone (core/sweep.hpp): its axes, its cases, one case run, and the table.
#include "core/sweep.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

using namespace terminus;
using ::testing::HasSubstr;
using ::testing::StartsWith;

namespace {

TEST(Sweep, AnAxisSplitsAtTopLevelCommasOnly) {
  const SweepAxis a = sweep_axis("X0=[1, 2],eye(2),ones(1, 2)");
  EXPECT_EQ(a.name, "X0");
  EXPECT_EQ(a.values, (std::vector<std::string>{"[1, 2]", "eye(2)", "ones(1, 2)"}));
  EXPECT_THROW(sweep_axis("=1,2"), UsageError);
  EXPECT_THROW(sweep_axis("k"), UsageError);
}

TEST(Sweep, CasesAreEveryCombinationTheLastAxisFastest) {
  const auto cases = sweep_cases({{"a", {"1", "2"}}, {"b", {"x", "y", "z"}}});
  ASSERT_EQ(cases.size(), 6u);
  EXPECT_EQ(cases[1].params, (std::vector<std::pair<std::string, std::string>>{{"a", "1"}, {"b", "y"}}));
  EXPECT_EQ(cases[3].params, (std::vector<std::pair<std::string, std::string>>{{"a", "2"}, {"b", "x"}}));
}

// x' = -k x from 1 to t = 2: |x(2)| = exp(-2k), for each k.
TEST(Sweep, ACaseRunsWithItsParametersAndTheTableHasEveryDigit) {
  const std::vector<SweepAxis> axes{{"k", {"1", "3"}}};
  auto cases = sweep_cases(axes);
  const SweepLoader load = [](const std::vector<std::pair<std::string, std::string>>& params) {
    language::LoadOptions o;
    o.overrides = params;
    return language::load_diagram_text("decay.tdl", "param k = 1\nx = integrator(-k*x, initial = 1)\nlog x\n"
                                                     "simulate stop = 2, solver = ode45, rtol = 1e-10, atol = 1e-12\n", o);
  };
  for (auto& c : cases) run_sweep_case(c, load, nullptr);
  for (size_t i = 0; i < cases.size(); ++i) {
    const double k = i == 0 ? 1 : 3;
    EXPECT_EQ(cases[i].status, "completed");
    ASSERT_EQ(cases[i].final_norms.size(), 1u);
    EXPECT_NEAR(cases[i].final_norms[0].second, std::exp(-2 * k), 1e-9 * std::exp(-2 * k) + 1e-12);
  }
  const SweepTable t = sweep_table(axes, cases);
  EXPECT_TRUE(t.all_completed);
  EXPECT_THAT(t.csv, StartsWith("k,|x|(end),steps,wall_s,status\n1,0.1353352832"));
  EXPECT_THAT(t.markdown, HasSubstr("| k | |x|(end) | steps | wall_s | status |"));
  EXPECT_THAT(t.markdown, HasSubstr("| 3 | 0.00247875 |"));
}

}  // namespace
