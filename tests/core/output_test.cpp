// CSV and JSON outputs, and atomic file writes.
#include "core/output/atomic_file.hpp"
#include "core/output/csv_writer.hpp"
#include "core/output/json_summary.hpp"
#include "tests/support/diagram_helpers.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

using namespace terminus;
using terminus::testing::run_text;

namespace {

const char* rotation =
    "X = [cos(t), -sin(t); sin(t), cos(t)]\nv = [t; 2*t]\nlog X, v, norm(X) as n\n"
    "simulate stop = 1, solver = ode1, step = 0.5\n";

std::vector<std::string> lines(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream in(s);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

TEST(Csv, HeaderIsOneBasedColumnMajor) {
  auto r = run_text(rotation);
  std::ostringstream out;
  write_csv(out, r.log);
  auto rows = lines(out.str());
  ASSERT_EQ(rows.size(), 4u);  // header + t = 0, 0.5, 1
  EXPECT_EQ(rows[0], "t,\"X(1,1)\",\"X(2,1)\",\"X(1,2)\",\"X(2,2)\",v(1),v(2),n");
}

TEST(Csv, ValuesReadBackExactly) {
  auto r = run_text(rotation);
  std::ostringstream out;
  write_csv(out, r.log);
  auto rows = lines(out.str());
  std::vector<double> values;
  std::istringstream row(rows[2]);
  for (std::string cell; std::getline(row, cell, ',');) values.push_back(std::stod(cell));
  ASSERT_EQ(values.size(), 8u);
  const double t = 0.5;
  EXPECT_EQ(values[0], t);
  EXPECT_EQ(values[1], std::cos(t));   // X(1,1)
  EXPECT_EQ(values[2], std::sin(t));   // X(2,1)
  EXPECT_EQ(values[3], -std::sin(t));  // X(1,2)
  EXPECT_EQ(values[4], std::cos(t));   // X(2,2)
  EXPECT_EQ(values[5], t);
  EXPECT_EQ(values[6], 2 * t);
  EXPECT_NEAR(values[7], std::sqrt(2.0), 1e-15);
}

TEST(Json, SummaryHasSolverStatisticsFinalValuesAndNorms) {
  auto r = run_text(rotation);
  SimulationSettings s;
  s.stop = 1;
  s.solver = "ode1";
  s.solver_options.step = 0.5;
  nlohmann::json j = run_summary_json("rotation.tdl", s, r.summary, r.log);
  EXPECT_EQ(j["status"], "completed");
  EXPECT_EQ(j["solver"]["name"], "ode1");
  EXPECT_EQ(j["solver"]["step"], 0.5);
  EXPECT_EQ(j["statistics"]["steps"], 2);
  EXPECT_EQ(j["statistics"]["derivative_evaluations"], r.summary.stats.derivative_evaluations);
  EXPECT_GE(j["wall_time_s"].get<double>(), 0.0);
  EXPECT_EQ(j["signals"]["X"]["rows"], 2);
  EXPECT_DOUBLE_EQ(j["signals"]["X"]["final"][0][1].get<double>(), -std::sin(1.0));  // row 1, column 2
  EXPECT_DOUBLE_EQ(j["signals"]["v"]["norm"].get<double>(), std::sqrt(5.0));
  EXPECT_NEAR(j["signals"]["n"]["final"][0][0].get<double>(), std::sqrt(2.0), 1e-15);
}

TEST(AtomicFile, ReplacesTheTargetAndLeavesNoTemporary) {
  auto dir = std::filesystem::temp_directory_path() / ("terminus-atomic-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  auto path = (dir / "out.csv").string();
  write_file_atomically(path, [](std::ostream& o) { o << "first\n"; });
  write_file_atomically(path, [](std::ostream& o) { o << "second\n"; });
  std::ifstream in(path);
  std::string content((std::istreambuf_iterator<char>(in)), {});
  EXPECT_EQ(content, "second\n");
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir), {}), 1);
  std::filesystem::remove_all(dir);
}

TEST(AtomicFile, AFailedWriteLeavesTheOldFileAndNoTemporary) {
  auto dir = std::filesystem::temp_directory_path() / ("terminus-atomic-fail-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  auto path = (dir / "out.csv").string();
  write_file_atomically(path, [](std::ostream& o) { o << "kept\n"; });
  EXPECT_THROW(write_file_atomically(path, [](std::ostream& o) {
                 o << "partial";
                 throw std::runtime_error("writer failed halfway");
               }),
               std::runtime_error);
  std::ifstream in(path);
  std::string content((std::istreambuf_iterator<char>(in)), {});
  EXPECT_EQ(content, "kept\n");
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir), {}), 1);
  EXPECT_THROW(write_file_atomically((dir / "missing" / "x.csv").string(), [](std::ostream& o) { o << "x"; }), std::runtime_error);
  std::filesystem::remove_all(dir);
}

}  // namespace
