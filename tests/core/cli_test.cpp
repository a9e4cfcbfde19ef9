// The terminus command: subcommands, options, exit codes and error format.
#include "tests/support/cli.hpp"
#include "tests/support/diagram_helpers.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

using namespace terminus::testing;
using ::testing::HasSubstr;
using ::testing::StartsWith;

namespace {

const char* decay = "param rate = 2\nx = integrator(-rate*x, initial = 1)\nlog x\nsimulate stop = 1, solver = ode4, step = 0.01\n";

std::string diagram(const std::string& name, const std::string& text) { return write_file(scratch_directory("cli-files") / name, text); }

TEST(Cli, RunPrintsASummaryAndExitsZero) {
  auto r = run_cli("run " + diagram("decay.tdl", decay));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("completed, t = 0 to 1, ode4 (step 0.01)"));
  EXPECT_THAT(r.out, HasSubstr("100 steps, 0 rejected, 401 derivative evaluations"));
  EXPECT_EQ(r.err, "");
}

TEST(Cli, JsonSummaryAndOptionsOverrideTheFile) {
  auto r = run_cli("run " + diagram("decay.tdl", decay) + " --json --solver ode45 --rtol 1e-10 --atol 1e-12 --stop 2 --set rate=3");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["solver"]["name"], "ode45");
  EXPECT_EQ(j["stop"], 2.0);
  EXPECT_NEAR(j["signals"]["x"]["final"][0][0].get<double>(), std::exp(-6.0), 1e-10);
}

// --atol takes one number per state element, comma-separated, as `simulate atol = [...]`
// does; the summaries give the vector, and a wrong length is exit code 2.
TEST(Cli, AtolTakesOnePerStateElement) {
  const std::string rober = source_path("examples/stiff/rober.tdl");
  auto r = run_cli("run " + rober + " --json --atol 1e-10,1e-16,1e-10");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["solver"]["atol"], nlohmann::json({1e-10, 1e-16, 1e-10}));
  EXPECT_THAT(run_cli("run " + rober + " --atol 1e-10,1e-16,1e-10").out, HasSubstr("atol 3 values from 1e-16 to 1e-10"));
  auto wrong = run_cli("run " + rober + " --atol 1e-10,1e-16");
  EXPECT_EQ(wrong.exit_code, 2);
  EXPECT_THAT(wrong.err, HasSubstr("error: atol has 2 entries, and the state vector has 3 elements"));
  auto negative = run_cli("run " + rober + " --atol 1e-10,-1,1");
  EXPECT_EQ(negative.exit_code, 2);
  EXPECT_THAT(negative.err, HasSubstr("error: atol entry 2 must be positive (--atol 1e-10,-1,1)"));
  auto scalar_only = run_cli("run " + rober + " --rtol 1e-6,1e-7");
  EXPECT_EQ(scalar_only.exit_code, 2);
}

// An algebraic loop is solved with a note on stderr, or, with --algebraic-loops error (over
// the file's setting), rejected with exit code 2; the JSON summary counts the Newton work.
TEST(Cli, AlgebraicLoopsAreSolvedWithANoteOrRejectedOnRequest) {
  const std::string loop = diagram("loop.tdl", "y = cos(y) + t\nlog y\nsimulate stop = 1\n");
  auto solved = run_cli("run " + loop + " --json");
  ASSERT_EQ(solved.exit_code, 0) << solved.err;
  EXPECT_THAT(solved.err, HasSubstr("loop.tdl:1:12: note: algebraic loop through 2 blocks, solved as an algebraic constraint on y (1x1)"));
  auto j = nlohmann::json::parse(solved.out);
  EXPECT_EQ(j["statistics"]["algebraic_unknowns"], 1);
  EXPECT_GT(j["statistics"]["algebraic_iterations"].get<long>(), j["statistics"]["derivative_evaluations"].get<long>());
  auto rejected = run_cli("check " + loop + " --algebraic-loops error");
  EXPECT_EQ(rejected.exit_code, 2);
  EXPECT_THAT(rejected.err, HasSubstr("error: algebraic loop through 2 blocks"));
  auto bad = run_cli("run " + loop + " --algebraic-loops sometimes");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_THAT(bad.err, HasSubstr("--algebraic-loops sometimes: must be one of solve, error"));
}

TEST(Cli, OutWritesTheCsv) {
  auto out = (scratch_directory("cli-out") / "run.csv").string();
  auto r = run_cli("run " + diagram("decay.tdl", decay) + " --quiet --log-step 0.5 --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "");
  std::string csv = slurp(out);
  EXPECT_THAT(csv, StartsWith("t,x\n0,1\n0.5,"));
  std::istringstream rows(csv);
  std::string line;
  int count = 0;
  while (std::getline(rows, line)) ++count;
  EXPECT_EQ(count, 4);  // header + 0, 0.5, 1
}

TEST(Cli, DiagramErrorsAreLocatedWithExitCode2) {
  auto file = diagram("bad.tdl", "x = integrator(-2*y, initial = 1)\n");
  auto r = run_cli("run " + file);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr(file + ":1:19: error: unknown name 'y'"));
  EXPECT_THAT(r.err, HasSubstr("    x = integrator(-2*y, initial = 1)\n                      ^"));
  EXPECT_EQ(r.out, "");
}

TEST(Cli, UnknownSetParameterIsExitCode2) {
  auto r = run_cli("run " + diagram("decay.tdl", decay) + " --set rte=3");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("--set rte: the diagram has no parameter 'rte'; did you mean 'rate'?"));
}

TEST(Cli, BadUsageIsExitCode2) {
  EXPECT_EQ(run_cli("run").exit_code, 2);
  EXPECT_EQ(run_cli("frobnicate").exit_code, 2);
  auto r = run_cli("run " + diagram("decay.tdl", decay) + " --step -1");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("error: step must be positive"));
  auto missing = run_cli("run /nonexistent/diagram.tdl");
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_THAT(missing.err, HasSubstr("/nonexistent/diagram.tdl cannot be opened"));
}

TEST(Cli, SimulationFailureIsExitCode1AndKeepsTheOutput) {
  auto out = (scratch_directory("cli-fail") / "run.csv").string();
  auto file = diagram("singular.tdl", "M = [1, 0; 0, 1 - t]\nx = integrator(M \\ ones(2, 1), initial = zeros(2, 1))\nlog x\n"
                                      "simulate stop = 2, solver = ode4, step = 0.25\n");
  auto r = run_cli("run " + file + " --quiet --out " + out);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("error: at t = 1: solve 'M \\ ones(2, 1)' (" + file + ":2): matrix is singular (rcond 0)"));
  std::string csv = slurp(out);
  EXPECT_THAT(csv, StartsWith("t,x(1),x(2)\n0,0,0\n0.25,"));
}

TEST(Cli, CheckListsBlocksInEvaluationOrderWithShapes) {
  auto r = run_cli("check " + diagram("decay.tdl", decay));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("evaluation order:"));
  EXPECT_THAT(r.out, HasSubstr("integrator   1x1"));
  EXPECT_THAT(r.out, HasSubstr("constants, computed once:"));
}

TEST(Cli, StopWhenEndsARunWithExitZeroAndTheSummarySaysWhyCheckListsRates) {
  const std::string ball = diagram("thrown.tdl",
                                   "h = integrator(v, initial = 0)\nv = integrator(-9.81 + 0*t, initial = 10)\ns = stop_when(h < 0)\n"
                                   "k = unit_delay(k + 1, sample_time = 0.5)\nlog h, k\nsimulate stop = 10, solver = ode45\n");
  auto r = run_cli("run " + ball);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("completed, t = 0 to 2.03874"));
  EXPECT_THAT(r.out, HasSubstr("stopped by stop_when 's'"));
  EXPECT_THAT(r.out, HasSubstr("1 zero crossings located"));
  EXPECT_THAT(r.out, HasSubstr("5 sample hits"));
  auto fixed = run_cli("run " + ball + " --solver ode4 --step 0.01");
  EXPECT_THAT(fixed.out, HasSubstr("zero crossings stepped over, not located (a fixed-step solver switches only at its steps)"));
  auto check = run_cli("check " + ball);
  EXPECT_THAT(check.out, HasSubstr("sample times: discrete 0.5"));
  EXPECT_THAT(check.out, HasSubstr("discrete 0.5"));
}

TEST(Cli, GraphIsGraphvizDot) {
  auto r = run_cli("graph " + diagram("decay.tdl", decay));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, StartsWith("digraph terminus {"));
  EXPECT_THAT(r.out, HasSubstr("[label=\"x\\nintegrator\""));
}

TEST(Cli, BlocksListsTheLibraryAndDocumentsOneBlock) {
  auto all = run_cli("blocks");
  ASSERT_EQ(all.exit_code, 0);
  EXPECT_THAT(all.out, HasSubstr("integrator"));
  EXPECT_THAT(all.out, HasSubstr("terminal"));
  auto one = run_cli("blocks terminal");
  EXPECT_EQ(one.exit_code, 0);
  EXPECT_THAT(one.out, HasSubstr("eq. (13)"));
  EXPECT_THAT(one.out, HasSubstr("derivative:"));
  EXPECT_THAT(one.out, HasSubstr("delta = 0.5"));
  auto unknown = run_cli("blocks integrater");
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_THAT(unknown.err, HasSubstr("did you mean 'integrator'?"));
}

TEST(Cli, HelpListsTheRunOptions) {
  auto r = run_cli("run --help");
  EXPECT_EQ(r.exit_code, 0);
  for (const char* option : {"--stop", "--solver", "--step", "--rtol", "--atol", "--set", "--out", "--json", "--quiet"})
    EXPECT_THAT(r.out, HasSubstr(option));
}

}  // namespace
