// Logs that stream: the CSV and MAT sinks against the closed form X(t) = B + t A of an
// integrator fed a constant (which ode4 integrates exactly), read back by a CSV parser and
// by GNU Octave; and what the in-memory log keeps.
#include "core/language/front_end.hpp"
#include "core/output/csv_writer.hpp"
#include "core/output/mat_writer.hpp"
#include "tests/support/cli.hpp"
#include "tests/support/diagram_helpers.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <sstream>

using namespace terminus;
using namespace terminus::testing;
using ::testing::HasSubstr;

namespace {

// X is 3 x 2; A(i, j) = i + 10 j and B(i, j) = -(i + j), 1-based; 50 steps of 0.02.
const char* ramp = R"(A = [11, 21; 12, 22; 13, 23]
X = integrator(A, initial = -[2, 3; 3, 4; 4, 5])
s = integrator(1, initial = 0)
log X
log s
simulate stop = 1, solver = ode4, step = 0.02
)";

double exact(Index i, Index j, double t) {  // 0-based i, j
  return -static_cast<double>(i + j + 2) + t * static_cast<double>((i + 1) + 10 * (j + 1));
}

std::string octave(const std::string& script) {
  const std::string out = (scratch_directory("log-sink") / "octave.out").string();
  std::system(("octave --no-gui --norc -q --eval \"" + script + "\" >" + out + " 2>&1").c_str());
  return slurp(out);
}

// The largest difference from the closed form over every sample of X and s in a MAT file,
// and the sample count, as Octave computes them.
std::string octave_errors(const std::string& mat) {
  return octave("d = load('" + mat + "'); [T, m, n] = size(d.X); e = 0; for i = 1:m, for j = 1:n, "
                "e = max(e, max(abs(d.X(:, i, j) - (-(i + j) + d.t * (i + 10 * j))))); end, end; "
                "printf('samples %d size %d %d end %.17g\\nerrors %.17g %.17g\\n', T, m, n, d.t(end), e, max(abs(d.s - d.t)));");
}

TEST(LogSinks, TheCsvStreamHoldsEverySampleOfTheClosedForm) {
  auto compiled = compile_text(ramp);
  auto loaded = language::load_diagram_text("ramp.tdl", ramp);
  Simulation sim(*compiled, loaded.settings);
  const std::string path = (scratch_directory("log-sink") / "ramp.csv").string();
  CsvFileSink csv(path);
  sim.add_sink(csv);
  sim.keep(KeptSamples::last);
  ASSERT_EQ(sim.run().status, RunStatus::completed);
  const std::string text = slurp(path);
  EXPECT_EQ(text.substr(0, text.find('\n')), "t,\"X(1,1)\",\"X(2,1)\",\"X(3,1)\",\"X(1,2)\",\"X(2,2)\",\"X(3,2)\",s");
  const auto rows = csv_rows(text);
  ASSERT_EQ(rows.size(), 51u);
  for (size_t k = 0; k < rows.size(); ++k) {
    ASSERT_EQ(rows[k].size(), 8u);
    const double t = rows[k][0];
    EXPECT_NEAR(t, 0.02 * static_cast<double>(k), 1e-14);
    for (Index j = 0; j < 2; ++j)
      for (Index i = 0; i < 3; ++i) EXPECT_NEAR(rows[k][static_cast<size_t>(1 + i + 3 * j)], exact(i, j, t), 1e-12) << k;
    EXPECT_NEAR(rows[k][7], t, 1e-13);
  }
  // Memory kept the final values only, and they are the last row's.
  ASSERT_EQ(sim.log().times.size(), 1u);
  EXPECT_EQ(sim.log().times[0], rows.back()[0]);
  EXPECT_EQ(sim.log().find("X")->values[5], rows.back()[6]);
}

TEST(LogSinks, MatFilesReadBackInOctaveBelowAndPastTheMemoryBudget) {
  auto loaded = language::load_diagram_text("ramp.tdl", ramp);
  const auto dir = scratch_directory("log-sink");
  // 64 bytes a sample: a budget of 1 KB makes the file MAT 7.3 after 16 samples, appended to
  // in blocks from then on; the default budget keeps it MAT 5, written at the end.
  for (size_t budget : {size_t{1024}, MatFileSink::default_memory_budget}) {
    auto compiled = compile_text(ramp);
    Simulation sim(*compiled, loaded.settings);
    const std::string path = (dir / ("ramp" + std::to_string(budget) + ".mat")).string();
    MatFileSink mat(path, loaded.settings, budget);
    sim.add_sink(mat);
    ASSERT_EQ(sim.run().status, RunStatus::completed);
    EXPECT_FALSE(std::filesystem::exists(path + ".tmp-" + std::to_string(::getpid())));
    const std::string out = octave_errors(path);
    EXPECT_THAT(out, HasSubstr("samples 51 size 3 2 end 1\n")) << "budget " << budget << ": " << out;
    std::istringstream errors(out.substr(out.find("errors ") + 7));
    double x_error = 1, s_error = 1;
    errors >> x_error >> s_error;
    EXPECT_LT(x_error, 1e-12) << out;
    EXPECT_LT(s_error, 1e-13) << out;
    // the header says which format: MAT 5 files begin with their text header, HDF5 files do not
    const bool mat5 = slurp(path).rfind("MATLAB 5.0 MAT-file", 0) == 0;
    EXPECT_EQ(mat5, budget == MatFileSink::default_memory_budget);
  }
}

TEST(LogSinks, TheInMemoryLogKeepsEverySampleByDefault) {
  RunResult r = run_text(ramp);
  ASSERT_EQ(r.log.times.size(), 51u);
  const LogChannel& x = *r.log.find("X");
  for (Index k = 0; k < 51; ++k) EXPECT_NEAR(x.sample(k)(2, 1), exact(2, 1, r.log.times[static_cast<size_t>(k)]), 1e-12);
}

}  // namespace
