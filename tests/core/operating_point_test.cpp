// Operating points: the archive keeps every kind of field exactly and refuses what does not
// match; a state file that is truncated, corrupt or of another version is refused; and for every
// registered solver a run paused at t1, saved, and resumed in a new process equals the
// uninterrupted run at every logged sample, bitwise, as does a run killed while it saves every
// so many seconds and resumed from its last save.
#include "core/operating_point.hpp"
#include "core/solvers/solver.hpp"
#include "tests/support/cli.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdio>
#include <thread>

namespace terminus::testing {
namespace {

using ::testing::HasSubstr;

TEST(StateArchive, RestoresEveryKindOfFieldExactly) {
  double real = 0.1 + 0.2;
  long count = -(1L << 40);
  bool flag = true;
  std::string text = "a text\nwith a newline";
  Vector v = Vector::LinSpaced(5, -1, std::nextafter(1.0, 2.0));
  Matrix m(2, 3);
  m << 1, 2, 3, 4, 5, std::numeric_limits<double>::denorm_min();
  SparseMatrix sparse(3, 3);
  sparse.insert(0, 0) = 1.5;
  sparse.insert(2, 1) = -2.25;
  sparse.makeCompressed();
  std::vector<int> ints = {3, -1, 7};
  std::vector<Vector> stages = {Vector::Constant(2, 1.0 / 3), Vector()};

  StateArchive saved;
  saved.part("one");
  saved("real", real);
  saved("count", count);
  saved("flag", flag);
  saved("text", text);
  saved("v", v);
  saved("m", m);
  saved("sparse", sparse);
  saved("ints", ints);
  saved("stages", stages);

  StateArchive a = StateArchive::restoring_from(saved.payload());
  double real2 = 0;
  long count2 = 0;
  bool flag2 = false;
  std::string text2;
  Vector v2;
  Matrix m2;
  SparseMatrix sparse2;
  std::vector<int> ints2;
  std::vector<Vector> stages2;
  a.part("one");
  a("real", real2);
  a("count", count2);
  a("flag", flag2);
  a("text", text2);
  a("v", v2);
  a("m", m2);
  a("sparse", sparse2);
  a("ints", ints2);
  a("stages", stages2);
  a.finish();
  EXPECT_EQ(real2, real);
  EXPECT_EQ(count2, count);
  EXPECT_EQ(flag2, flag);
  EXPECT_EQ(text2, text);
  EXPECT_EQ(v2, v);
  EXPECT_EQ(m2, m);
  EXPECT_EQ(Matrix(sparse2), Matrix(sparse));
  EXPECT_EQ(sparse2.nonZeros(), 2);
  EXPECT_EQ(ints2, ints);
  ASSERT_EQ(stages2.size(), 2u);
  EXPECT_EQ(stages2[0], stages[0]);
  EXPECT_EQ(stages2[1].size(), 0);
}

TEST(StateArchive, RefusesAFieldOfAnotherNameKindOrValue) {
  StateArchive saved;
  saved.part("solver ode45");
  double h = 0.01;
  saved("h", h);
  saved.require("stop", "10");

  double x = 0;
  StateArchive other_part = StateArchive::restoring_from(saved.payload());
  EXPECT_THROW(
      {
        try {
          other_part.part("solver ode23");
        } catch (const OperatingPointError& e) {
          EXPECT_THAT(e.what(), HasSubstr("expected the part solver ode23, found solver ode45"));
          throw;
        }
      },
      OperatingPointError);

  StateArchive other_name = StateArchive::restoring_from(saved.payload());
  other_name.part("solver ode45");
  EXPECT_THROW(other_name("step", x), OperatingPointError);

  StateArchive other_kind = StateArchive::restoring_from(saved.payload());
  other_kind.part("solver ode45");
  long as_count = 0;
  EXPECT_THROW(other_kind("h", as_count), OperatingPointError);

  StateArchive other_value = StateArchive::restoring_from(saved.payload());
  other_value.part("solver ode45");
  other_value("h", x);
  EXPECT_EQ(x, 0.01);
  try {
    other_value.require("stop", "20");
    FAIL() << "another stop was accepted";
  } catch (const OperatingPointError& e) {
    EXPECT_THAT(e.what(), HasSubstr("its stop is 10, this run's 20"));
  }

  StateArchive more = StateArchive::restoring_from(saved.payload());
  more.part("solver ode45");
  more("h", x);
  EXPECT_THROW(more.finish(), OperatingPointError);  // stop is left unread
}

// A payload that claims more than it holds (a field of 2^60 reals) is refused before any memory
// is taken for it: an OperatingPointError, not std::bad_alloc.
TEST(StateArchive, RefusesASizeLargerThanThePayload) {
  StateArchive saved;
  Matrix m = Matrix::Ones(2, 2);
  saved("m", m);
  std::string payload = saved.payload();
  const size_t count_at = sizeof(std::uint16_t) + 1 + 1;  // after the name's length, "m" and the kind
  const std::uint64_t huge = std::uint64_t{1} << 60;
  payload.replace(count_at, sizeof huge, reinterpret_cast<const char*>(&huge), sizeof huge);
  StateArchive a = StateArchive::restoring_from(payload);
  Matrix back;
  try {
    a("m", back);
    FAIL() << "a size of 2^60 was accepted";
  } catch (const OperatingPointError& e) {
    EXPECT_THAT(e.what(), HasSubstr("impossible size"));
  }
}

// The file's checks: each damage is named.
TEST(StateFile, RefusesATruncatedCorruptOrForeignFile) {
  auto dir = scratch_directory("state-file");
  const std::string path = (dir / "s.top").string();
  StateArchive saved;
  saved.part("run");
  Vector x = Vector::LinSpaced(100, 0, 1);
  saved("x", x);
  write_operating_point(path, saved);
  {
    StateArchive a = read_operating_point(path);
    Vector back;
    a.part("run");
    a("x", back);
    a.finish();
    EXPECT_EQ(back, x);
  }
  const std::string bytes = slurp(path);
  auto refused_with = [&](const std::string& content, const std::string& why) {
    std::ofstream(path, std::ios::binary) << content;
    try {
      read_operating_point(path);
      ADD_FAILURE() << "accepted a file that should give: " << why;
    } catch (const OperatingPointError& e) {
      EXPECT_THAT(e.what(), HasSubstr(why));
    }
  };
  refused_with(bytes.substr(0, bytes.size() - 9), "truncated");
  std::string flipped = bytes;
  flipped[flipped.size() - 20] ^= 0x10;
  refused_with(flipped, "corrupt");
  refused_with(bytes + "x", "longer than it says");
  std::string other_version = bytes;
  other_version.replace(other_version.find("version 1"), 9, "version 7");
  refused_with(other_version, "another version");
  refused_with("t,x\n0,1\n", "not a terminus state file");
}

// Continuous states driven by t, a unit delay and band-limited noise at two rates, a relay that
// switches where x crosses its points (a zero crossing the adaptive solvers locate), and an
// integrator reset where the relay's input falls through 0.
const char* const mixed_diagram =
    "param k = 2\n"
    "x = integrator(-k * x + sin(3 * t) + 0.5 * r, initial = [1; -1])\n"
    "r = relay(x(1), on_point = 0.3, off_point = -0.3, on_value = 1, off_value = -1)\n"
    "c = integrator(1 + 0 * t, x(2), initial = 0, reset = \"falling\")\n"
    "n = band_limited_white_noise(power = 0.01, sample_time = 0.1)\n"
    "d = unit_delay(x + n, sample_time = 0.25)\n"
    "log x, r, c, d\n"
    "simulate stop = 4\n";

std::vector<std::string> csv_lines(const std::string& path, bool header) {
  std::istringstream in(slurp(path));
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  if (!header && !lines.empty()) lines.erase(lines.begin());
  return lines;
}

// Runs `file` (with `options`) through, and again paused at `pause_at` with its state saved and
// then resumed in a new process; the two parts' samples, joined, must be the whole run's, row
// by row as written (every digit). Returns the resumed run's JSON summary.
nlohmann::json expect_resumed_run_is_the_whole_run(const std::string& file, const std::string& options, const std::string& pause_at) {
  const std::filesystem::path dir = std::filesystem::path(file).parent_path();
  const std::string state = (dir / "paused.top").string(), full = (dir / "full.csv").string(), first = (dir / "first.csv").string(),
                    second = (dir / "second.csv").string();
  CliResult r = run_cli("run " + file + options + " --out " + full + " -q");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  r = run_cli("run " + file + options + " --out " + first + " --save-state " + state + " --pause-at " + pause_at + " -q");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  r = run_cli("run " + file + options + " --out " + second + " --resume " + state + " --json");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  if (r.exit_code != 0) return {};
  const auto whole = csv_lines(full, true), before = csv_lines(first, true), after = csv_lines(second, false);
  EXPECT_GT(before.size(), 10u);
  EXPECT_GT(after.size(), 10u) << "the resumed run logged almost nothing";
  std::vector<std::string> joined = before;
  joined.insert(joined.end(), after.begin(), after.end());
  EXPECT_EQ(joined.size(), whole.size());
  for (size_t i = 0; i < std::min(whole.size(), joined.size()); ++i)
    if (joined[i] != whole[i]) {
      ADD_FAILURE() << "row " << i << " of " << full << ": " << whole[i] << "; paused and resumed: " << joined[i];
      break;
    }
  return nlohmann::json::parse(r.out);
}

class EverySolver : public ::testing::TestWithParam<std::string> {};

TEST_P(EverySolver, ResumesAPausedRunBitwise) {
  const std::string solver = GetParam();
  auto dir = scratch_directory("resume-" + solver);
  const std::string file = (dir / "mixed.tdl").string();
  std::ofstream(file) << mixed_diagram;
  const std::string options = " --solver " + solver + (solver_info(solver).adaptive ? "" : " --step 1e-3");
  const auto summary = expect_resumed_run_is_the_whole_run(file, options, "1.3");
  ASSERT_FALSE(summary.is_null());
  EXPECT_EQ(summary["status"], "completed");
  EXPECT_GE(summary["resumed_from"].get<double>(), 1.3);
  // The counts go on as well: the resumed run reports the whole run's steps.
  const CliResult r = run_cli("run " + file + options + " --json");
  EXPECT_EQ(nlohmann::json::parse(r.out)["statistics"]["steps"], summary["statistics"]["steps"]);
}

INSTANTIATE_TEST_SUITE_P(Registered, EverySolver, ::testing::ValuesIn(solver_names()), [](const auto& info) { return info.param; });

// A run saved every 0.2 s of wall time and killed (SIGKILL: no chance to save at its end) goes on
// from its last save, and every sample it logs is the uninterrupted run's.
TEST(OperatingPoints, AKilledRunGoesOnFromItsLastPeriodicSave) {
  auto dir = scratch_directory("killed");
  const std::string file = (dir / "long.tdl").string(), state = (dir / "periodic.top").string();
  std::ofstream(file) << "param n = 50000\n"
                         "x = integrator(-x + sin(3*t) * ones(n, 1), initial = (1:n)' / n)\n"
                         "s = ones(1, n) * x\n"
                         "log s\n"
                         "simulate stop = 3, solver = ode4, step = 1e-3, log_step = 0.01\n";
  const std::string full = (dir / "full.csv").string(), resumed = (dir / "resumed.csv").string();
  ASSERT_EQ(run_cli("run " + file + " --out " + full + " -q").exit_code, 0);

  const std::string pid_file = (dir / "pid").string();
  ASSERT_EQ(std::system((std::string(TERMINUS_CLI) + " run " + file + " --save-state " + state + " --save-every 0.2 -q >/dev/null 2>&1 & echo $! > " +
                         pid_file).c_str()),
            0);
  const auto begun = std::chrono::steady_clock::now();
  while (!std::filesystem::exists(state) && std::chrono::steady_clock::now() - begun < std::chrono::seconds(120))
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_TRUE(std::filesystem::exists(state)) << "no state saved in 120 s";
  std::system(("kill -9 $(cat " + pid_file + ") 2>/dev/null; sleep 0.2").c_str());

  CliResult r = run_cli("run " + file + " --out " + resumed + " --resume " + state + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const double from = nlohmann::json::parse(r.out)["resumed_from"].get<double>();
  ASSERT_LT(from, 2.9) << "the run ended before it was killed: make the diagram longer";
  const auto whole = csv_rows(slurp(full)), after = csv_rows(slurp(resumed));
  ASSERT_GT(after.size(), 5u);
  size_t first = 0;
  while (first < whole.size() && whole[first][0] <= from) ++first;
  ASSERT_EQ(whole.size() - first, after.size()) << "resumed from t = " << from;
  for (size_t i = 0; i < after.size(); ++i) ASSERT_EQ(after[i], whole[first + i]) << "the sample at t = " << after[i][0];
}

// KLU refactors with the pivots of its last fresh factorisation: M = [t - 1, 1; 1, 0.5] is
// factored with the diagonal pivot until t = 1, where that pivot is 0 and KLU pivots afresh, off
// the diagonal; at t = 1.5 a fresh factorisation would take the diagonal again. The resumed run
// repivots where the saved one last did, and its solutions are the uninterrupted run's, bitwise.
TEST(OperatingPoints, AKluSolveGoesOnWithThePivotsItHad) {
  auto dir = scratch_directory("pivots");
  const std::string file = (dir / "pivots.tdl").string();
  std::ofstream(file) << "M = spdiags([t - 1; 0.5]) + tridiag(2, 1, 0, 1)\n"
                         "y = solve(M, [1; 3] + [sin(t); cos(t)], method = \"klu\", rcond_min = 1e-7)\n"
                         "x = integrator(y - x, initial = [0; 0])\n"
                         "log x, y\n"
                         "simulate stop = 2, solver = ode4, step = 1e-3\n";
  const CliResult r = run_cli("run " + file + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["blocks"]["y"]["factorisations"], 2) << "the pivots did not change at t = 1";
  expect_resumed_run_is_the_whole_run(file, "", "1.5");
}

// A run saved at its end (t = 2, a sample hit) goes on to a later stop, and is then the run to
// that stop from the start: for an explicit and the implicit solver.
TEST(OperatingPoints, ARunSavedAtItsStopGoesOnToALaterOne) {
  auto dir = scratch_directory("later-stop");
  const std::string file = (dir / "mixed.tdl").string(), state = (dir / "end.top").string();
  std::ofstream(file) << mixed_diagram;
  for (const std::string solver : {"ode45", "radau5"}) {
    const std::string full = (dir / "full.csv").string(), first = (dir / "first.csv").string(), second = (dir / "second.csv").string();
    ASSERT_EQ(run_cli("run " + file + " --solver " + solver + " --stop 4 --out " + full + " -q").exit_code, 0);
    ASSERT_EQ(run_cli("run " + file + " --solver " + solver + " --stop 2 --out " + first + " --save-state " + state + " -q").exit_code, 0);
    const CliResult r = run_cli("run " + file + " --solver " + solver + " --stop 4 --out " + second + " --resume " + state + " -q");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    auto joined = csv_lines(first, true);
    const auto after = csv_lines(second, false), whole = csv_lines(full, true);
    ASSERT_GT(after.size(), 10u) << solver;
    joined.insert(joined.end(), after.begin(), after.end());
    EXPECT_EQ(joined, whole) << solver;
    const CliResult earlier = run_cli("run " + file + " --solver " + solver + " --stop 1 --resume " + state + " -q");
    EXPECT_EQ(earlier.exit_code, 2);
    EXPECT_THAT(earlier.err, HasSubstr("past this run's stop time 1"));
  }
}

// Another parameter, another solver or a damaged file: exit code 2 and the reason; nothing run.
TEST(OperatingPoints, AStateOfAnotherRunOrADamagedOneIsRefused) {
  auto dir = scratch_directory("refused");
  const std::string file = (dir / "mixed.tdl").string(), state = (dir / "s.top").string();
  std::ofstream(file) << mixed_diagram;
  ASSERT_EQ(run_cli("run " + file + " --save-state " + state + " --pause-at 1 -q").exit_code, 0);
  auto refused = [&](const std::string& options, const std::string& why) {
    CliResult r = run_cli("run " + file + " --resume " + state + " " + options + " -q");
    EXPECT_EQ(r.exit_code, 2) << options;
    EXPECT_THAT(r.err, HasSubstr(why)) << options;
  };
  refused("--set k=3", "its parameter k is 1x1:2, this run's 1x1:3");
  refused("--solver ode23", "its solver is ode45, this run's ode23");
  const CliResult nowhere = run_cli("run " + file + " --save-state " + (dir / "no-such-directory" / "s.top").string() + " -q");
  EXPECT_EQ(nowhere.exit_code, 2);
  EXPECT_THAT(nowhere.err, HasSubstr("cannot write in"));  // before the run, not after it
  std::string bytes = slurp(state);
  bytes[bytes.size() / 2] ^= 0x01;
  std::ofstream(state, std::ios::binary) << bytes;
  refused("", "corrupt");
  std::ofstream(state, std::ios::binary) << bytes.substr(0, 100);
  refused("", "truncated");
}

}  // namespace
}  // namespace terminus::testing
