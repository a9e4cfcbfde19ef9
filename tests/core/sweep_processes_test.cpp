// The sweep's cases in processes of their own (core/cli/sweep_processes): `mpirun -n 3 terminus
// sweep`, every case against its own single run (terminus run --json), bitwise, and the table
// against the one-process sweep's; on MPI's ranks and on one machine (--jobs), a case whose
// process is killed is reported in the table while the others complete. OpenMPI refuses root
// unless told: its two variables are set here, for these commands only.
#include "tests/support/cli.hpp"
#include "tests/support/diagram_helpers.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <csignal>
#include <cmath>
#include <cstdio>
#include <map>
#include <regex>
#include <thread>

namespace terminus::testing {
namespace {

using ::testing::HasSubstr;

const std::string mpirun =
    "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 ASAN_OPTIONS=detect_leaks=0 mpirun --oversubscribe -n 3 ";

bool have_mpirun() { return std::system("command -v mpirun >/dev/null 2>&1") == 0; }

// The CSV as rows of named cells.
std::vector<std::map<std::string, std::string>> table_of(const std::string& csv) {
  std::istringstream in(csv);
  std::string line;
  std::vector<std::string> header;
  std::vector<std::map<std::string, std::string>> rows;
  for (bool first = true; std::getline(in, line); first = false) {
    std::vector<std::string> cells;
    std::istringstream fields(line);
    for (std::string c; std::getline(fields, c, ',');) cells.push_back(c.size() > 1 && c.front() == '"' ? c.substr(1, c.size() - 2) : c);
    if (first) {
      header = cells;
      continue;
    }
    std::map<std::string, std::string> row;
    for (size_t k = 0; k < cells.size() && k < header.size(); ++k) row[header[k]] = cells[k];
    rows.push_back(row);
  }
  return rows;
}

std::string znn_diagram(const std::filesystem::path& dir) {
  return write_file(dir / "net.tdl", "use \"" + source_path("diagrams/lib/znn.tdl") +
                                         "\"\nparam kappa = 5\nparam delta = 0.5\n"
                                         "A = [sin(3*t), cos(3*t); -cos(3*t), sin(3*t)]\n"
                                         "X, E, J_E = znn(A, eye(2), initial = zeros(2, 2), gain = kappa, delta = delta)\n"
                                         "log X, J_E\nsimulate stop = 1, solver = radau5, rtol = 1e-8, atol = 1e-10\n");
}

TEST(MpiSweep, EveryCaseIsItsSingleRunBitwise) {
  ASSERT_TRUE(have_mpirun()) << "mpirun not found: `make deps` installs OpenMPI (openmpi-bin, libopenmpi-dev)";
  auto dir = scratch_directory("mpi-sweep");
  const std::string file = znn_diagram(dir), sets = " --set kappa=5,8,10,12 --set delta=0.5,0.3,0.7";
  const std::string command = mpirun + TERMINUS_CLI + " sweep " + file + sets + " -q --out " + (dir / "mpi").string() + " >" +
                              (dir / "mpi.out").string() + " 2>&1";
  const int status = std::system(command.c_str());
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << slurp((dir / "mpi.out").string());
  const auto mpi = table_of(slurp((dir / "mpi.csv").string()));
  ASSERT_EQ(mpi.size(), 12u);
  ASSERT_EQ(run_cli("sweep " + file + sets + " -q --jobs 2 --out " + (dir / "threads").string()).exit_code, 0);
  const auto threads = table_of(slurp((dir / "threads.csv").string()));
  ASSERT_EQ(threads.size(), 12u);
  for (size_t k = 0; k < 12; ++k) {
    const auto& row = mpi[k];
    EXPECT_EQ(row.at("status"), "completed");
    auto single = run_cli("run " + file + " --set kappa=" + row.at("kappa") + " --set delta=" + row.at("delta") + " --json");
    ASSERT_EQ(single.exit_code, 0) << single.err;
    const nlohmann::json j = nlohmann::json::parse(single.out);
    for (const char* name : {"X", "J_E"})
      EXPECT_EQ(std::stod(row.at("|" + std::string(name) + "|(end)")), j["signals"][name]["norm"].get<double>()) << "case " << k << " " << name;
    ASSERT_EQ(j["settling_times"].size(), 1u);
    EXPECT_EQ(std::stod(row.at("settling J_E")), j["settling_times"][0]["measured"].get<double>()) << "case " << k;
    EXPECT_EQ(std::stol(row.at("steps")), j["statistics"]["steps"].get<long>()) << "case " << k;
    for (const auto& [column, value] : row)  // and the one-process sweep's table, cell for cell
      if (column != "wall_s") EXPECT_EQ(value, threads[k].at(column)) << "case " << k << " " << column;
  }
}

// Runs the sweep `command` (its stderr, where it says which process runs which case, read
// here), kills the process of the case `announced` names as soon as it is said, and checks that
// the table reports that case killed and every other one completed, with its closed-form value.
void expect_killed_case_reported(const std::string& command, const std::regex& announced, size_t victim, size_t count,
                                 const std::filesystem::path& table_file) {
  FILE* stderr_of_sweep = popen((command + " 2>&1 >/dev/null").c_str(), "r");
  ASSERT_NE(stderr_of_sweep, nullptr);
  std::string said;
  long killed = 0;
  char line[1024];
  while (std::fgets(line, sizeof line, stderr_of_sweep)) {
    said += line;
    std::cmatch match;
    if (!killed && std::regex_search(line, match, announced)) {
      killed = std::stol(match[1].str());
      // terminus started afresh on the sweep's command line for this case, not a fork of the
      // sweep (whose child can wait for ever on a lock another thread held). The sweep goes on
      // as soon as the child's exec has begun: its command line may take a moment to appear.
      const std::string wanted = std::string("\0--case\0", 8) + std::to_string(victim) + std::string("\0", 1);
      std::string cmdline;
      for (int tries = 0; tries < 200 && cmdline.find(wanted) == std::string::npos; ++tries) {
        if (tries > 0) std::this_thread::sleep_for(std::chrono::milliseconds(10));
        cmdline = slurp("/proc/" + std::to_string(killed) + "/cmdline");
      }
      EXPECT_THAT(cmdline, HasSubstr(std::string("sweep\0", 6))) << "process " << killed;
      EXPECT_THAT(cmdline, HasSubstr(wanted)) << "process " << killed;
      EXPECT_EQ(::kill(static_cast<pid_t>(killed), SIGKILL), 0);
    }
  }
  const int status = pclose(stderr_of_sweep);
  ASSERT_NE(killed, 0) << said;
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 1) << said;  // a case did not complete
  EXPECT_THAT(said, HasSubstr("error: case " + std::to_string(victim) + " (slow = 1): killed by signal 9\n"));
  const auto table = table_of(slurp(table_file.string()));
  ASSERT_EQ(table.size(), count);
  for (size_t k = 0; k < count; ++k) {
    EXPECT_EQ(table[k].at("status"), k == victim ? "killed by signal 9" : "completed") << "case " << k;
    if (k != victim) EXPECT_NEAR(std::stod(table[k].at("|x|(end)")), std::exp(-1.0), 1e-10) << "case " << k;  // x(1) = e^-1, ode4's error ~1e-14
  }
  EXPECT_EQ(table[victim].at("|x|(end)"), "nan");
}

// A sweep's child process: `--case k` runs case k alone and prints its row (with the case's
// index), whose values are the single run's; a case that fails says why, on stderr and in the row.
TEST(SweepProcesses, OneCaseRunsAloneAndPrintsItsRow) {
  auto dir = scratch_directory("one-case");
  const std::string file = znn_diagram(dir);
  const CliResult r = run_cli("sweep " + file + " --set kappa=5,8 --set delta=0.5,0.3 --case 2");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto rows = table_of(r.out);
  ASSERT_EQ(rows.size(), 1u) << r.out;
  EXPECT_EQ(rows[0].at("case"), "2");
  EXPECT_EQ(rows[0].at("kappa"), "8");
  EXPECT_EQ(rows[0].at("delta"), "0.5");
  EXPECT_EQ(rows[0].at("status"), "completed");
  const auto single = run_cli("run " + file + " --set kappa=8 --set delta=0.5 --json");
  ASSERT_EQ(single.exit_code, 0) << single.err;
  EXPECT_EQ(std::stod(rows[0].at("|X|(end)")), nlohmann::json::parse(single.out)["signals"]["X"]["norm"].get<double>());

  const CliResult failed = run_cli("sweep " + file + " --set kappa=5,-1 --case 1");
  ASSERT_EQ(failed.exit_code, 0) << failed.err;  // the row says it; the sweep that asked reports it
  EXPECT_EQ(table_of(failed.out).at(0).at("status"), "failed") << failed.out;
  EXPECT_THAT(failed.err, HasSubstr("error: case 1: "));
  EXPECT_EQ(run_cli("sweep " + file + " --set kappa=5,8 --case 2").exit_code, 2);  // there are two
}

// The case with slow = 1 integrates 2 10^6 states for 1000 steps (a minute or more); the others one state.
std::string slow_diagram(const std::filesystem::path& dir) {
  return write_file(dir / "slow.tdl",
                    "param slow = 0\nx = integrator(-x, initial = ones(1 + slow*2000000, 1))\nlog x\n"
                    "simulate stop = 1, solver = ode4, step = 1e-3\n");
}

TEST(MpiSweep, AKilledCaseIsReportedAndTheOthersComplete) {
  ASSERT_TRUE(have_mpirun()) << "mpirun not found: `make deps` installs OpenMPI (openmpi-bin, libopenmpi-dev)";
  auto dir = scratch_directory("mpi-kill");
  // Without -q each rank says, on stderr, which process runs which case: that is the one killed.
  expect_killed_case_reported(mpirun + TERMINUS_CLI + " sweep " + slow_diagram(dir) + " --set slow=0,0,0,0,0,0,0,1,0,0,0,0 --out " + (dir / "t").string(),
                              std::regex(R"(case 7 of 12 on rank [12] \(process ([0-9]+)\))"), 7, 12, dir / "t.csv");
}

// Without MPI, --jobs 2: each case in a child process of the sweep, which says which.
TEST(SweepProcesses, AKilledCaseOnOneMachineIsReportedAndTheOthersComplete) {
  auto dir = scratch_directory("jobs-kill");
  expect_killed_case_reported(std::string(TERMINUS_CLI) + " sweep " + slow_diagram(dir) + " --set slow=0,0,0,1,0,0 --jobs 2 --out " + (dir / "t").string(),
                              std::regex(R"(case 3 of 6 \(process ([0-9]+)\))"), 3, 6, dir / "t.csv");
}

}  // namespace
}  // namespace terminus::testing
