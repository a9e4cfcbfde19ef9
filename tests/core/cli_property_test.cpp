// A property of the command line: any combination of subcommands, options and values (negative,
// zero, huge, NaN, empty, non-numeric, misspelt) ends with exit 0, 1 or 2 and, when it is not
// 0, a message on stderr; never a crash, an internal error (3), a sanitizer report or a hang.
// A run still going after a few seconds is sent SIGINT, and must then stop (exit 1) at once.
//
// The short form (a fixed seed, 60 command lines) is part of `make test` and of the sanitizer
// build's tests; `make property-cli` runs it for TERMINUS_CLI_PROPERTY_SECONDS (600) under
// ASan and UBSan, from TERMINUS_CLI_PROPERTY_SEED.
#include "tests/support/cli.hpp"
#include "tests/support/diagram_helpers.hpp"

#include "core/solvers/solver.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

using namespace terminus::testing;

namespace {

std::string quoted(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

class CommandLines {
 public:
  CommandLines(unsigned seed, const std::filesystem::path& dir) : random_(seed), dir_(dir) {
    files_ = {write_file(dir / "decay.tdl", "param k = 2\nx = integrator(-k*x + sin(t), initial = [1; 2])\nlog x\n"),
              write_file(dir / "stiff.tdl", "x = integrator(-1000 * (x - cos(t)), initial = 0)\nlog x, der(x) as dx\n"),
              write_file(dir / "empty.tdl", ""),
              write_file(dir / "broken.tdl", "x = integrator(\n"),
              write_file(dir / "sqrt.tdl", "y = sqrt(1 - t)\nx = integrator(y, initial = 0)\nlog x\n"),
              source_path("diagrams/inverse_terminal.tdl"),
              source_path("diagrams/left_inverse_terminal.tdl"),
              (dir / "missing.tdl").string(),
              dir.string()};
    for (const auto& n : terminus::solver_names()) solvers_.push_back(n);
    solvers_.insert(solvers_.end(), {"", "ode99", "RADAU5", "ode4 "});
  }

  std::string next() {
    switch (pick(10)) {
      case 0: return "check " + file() + maybe(" --set " + quoted(set()));
      case 1: return "graph " + file();
      case 2: return "blocks" + maybe(" " + one_of({"integrator", "terminal", "nosuch", "", "solve", "-x"}));
      case 3: return "plot " + file() + maybe(" --out " + output()) + maybe(" --logy");
      case 4: return "sweep " + file() + " --set " + quoted("k=" + value() + "," + value()) + maybe(" -j " + quoted(value())) +
                     " -q --out " + quoted((dir_ / "sweep").string());
      case 5: return one_of({"", "--help", "frobnicate", "run", "run --stop", "--version", "run --help"});
      default: return run();
    }
  }

 private:
  std::string run() {
    std::string c = "run " + file();
    static const std::vector<std::string> numeric = {"--start", "--stop", "--step", "--rtol", "--atol", "--initial-step",
                                                     "--max-step", "--min-step", "--max-steps", "--log-step"};
    const int options = pick(6);
    for (int i = 0; i < options; ++i) {
      switch (pick(5)) {
        case 0: c += " --solver " + quoted(one_of(solvers_)); break;
        case 1: c += " --set " + quoted(set()); break;
        case 2: c += " --" + one_of({"out", "plot"}) + " " + output(); break;
        case 3: c += " " + one_of({"--json", "-q", "--logy", "--quiet", "--nosuch", "-x"}); break;
        default: c += " " + one_of(numeric) + " " + quoted(value());
      }
    }
    return c;
  }
  std::string value() {
    return one_of({"-1", "0", "1", "2", "0.5", "1e-3", "1e-12", "1e308", "-1e308", "nan", "NaN", "inf", "-inf", "", "abc", "1e",
                   "0x10", "3.5", "100000000000000000000", "1e-320", "[1, 2]", "eye(2)"});
  }
  std::string set() { return one_of({"k", "k=", "=3", "nosuch", "nosuch=1", "k=(", "k=ones(5000, 5000)"}) + "=" + value(); }
  std::string output() {
    return quoted(one_of({(dir_ / "o.csv").string(), (dir_ / "o.mat").string(), (dir_ / "o.txt").string(), (dir_ / "p.png").string(),
                          (dir_ / "p.svg").string(), "/nonexistent/directory/o.csv", ""}));
  }
  std::string file() { return quoted(one_of(files_)); }
  std::string maybe(const std::string& s) { return pick(2) ? s : ""; }
  int pick(int n) { return std::uniform_int_distribution<int>(0, n - 1)(random_); }
  std::string one_of(const std::vector<std::string>& v) { return v[static_cast<size_t>(pick(static_cast<int>(v.size())))]; }

  std::mt19937 random_;
  std::filesystem::path dir_;
  std::vector<std::string> files_, solvers_;
};

double environment(const char* name, double fallback) {
  const char* v = std::getenv(name);
  return v && *v ? std::atof(v) : fallback;
}

TEST(CliProperty, EveryCommandLineEndsWithADocumentedExitCodeAndAMessage) {
  const double seconds = environment("TERMINUS_CLI_PROPERTY_SECONDS", 0);
  const auto seed = static_cast<unsigned>(environment("TERMINUS_CLI_PROPERTY_SEED", 1));
  const auto dir = scratch_directory("cli-property");
  CommandLines lines(seed, dir);
  const auto begun = std::chrono::steady_clock::now();
  long cases = 0, interrupted = 0;
  for (;; ++cases) {
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - begun).count();
    if (seconds > 0 ? elapsed >= seconds : cases >= 60) break;
    const std::string args = lines.next();
    // After 4 s, SIGINT; 10 s later, SIGKILL, which would be a hang (exit 137).
    const std::string command = "cd " + quoted(dir.string()) + " && timeout --preserve-status -s INT -k 10 4 " +
                                std::string(TERMINUS_CLI) + " " + args;
    const std::string out = (dir / "stdout").string(), err = (dir / "stderr").string();
    const int status = std::system((command + " </dev/null >" + out + " 2>" + err).c_str());
    const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    const std::string stderr_text = slurp(err);
    SCOPED_TRACE("terminus " + args + "\n" + stderr_text.substr(0, 2000));
    ASSERT_TRUE(code == 0 || code == 1 || code == 2) << "exit " << code;
    if (code != 0) ASSERT_FALSE(stderr_text.empty()) << "no message";
    ASSERT_EQ(stderr_text.find("internal error"), std::string::npos);
    ASSERT_EQ(stderr_text.find("Sanitizer"), std::string::npos);
    ASSERT_EQ(stderr_text.find("runtime error:"), std::string::npos);
    if (stderr_text.find("interrupted at t =") != std::string::npos) ++interrupted;
  }
  std::printf("cli property: %ld command lines (seed %u, %.0f s), %ld interrupted after 4 s\n", cases, seed,
              std::chrono::duration<double>(std::chrono::steady_clock::now() - begun).count(), interrupted);
}

}  // namespace
