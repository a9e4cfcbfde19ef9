// The tools around a run, each with the real program: MAT files read by GNU Octave, plots
// by gnuplot, graphs by Graphviz dot, a progress line on a terminal, parameter sweeps.
#include "tests/support/cli.hpp"
#include "tests/support/diagram_helpers.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <set>
#include <nlohmann/json.hpp>

#include <cstdint>
#include <sstream>

using namespace terminus::testing;
using ::testing::HasSubstr;

namespace {

std::string shell(const std::string& command) {
  std::string out_path = (scratch_directory("ecosystem") / "shell.out").string();
  std::system((command + " >" + out_path + " 2>&1").c_str());
  return slurp(out_path);
}

TEST(MatFile, OctaveReadsTheSameValuesAsTheCsv) {
  auto dir = scratch_directory("mat");
  const std::string base = "run " + source_path("diagrams/left_inverse_terminal.tdl") + " --stop 1 --log-step 0.25 -q --out ";
  ASSERT_EQ(run_cli(base + (dir / "run.mat").string()).exit_code, 0);
  ASSERT_EQ(run_cli(base + (dir / "run.csv").string()).exit_code, 0);
  // the last CSV row: t, X (2x3, column-major), X_true, E, J_E
  std::istringstream csv(slurp((dir / "run.csv").string()));
  std::string line, last;
  while (std::getline(csv, line)) last = line;
  std::vector<double> row;
  std::istringstream cells(last);
  for (std::string cell; std::getline(cells, cell, ',');) row.push_back(std::stod(cell));
  ASSERT_EQ(row.size(), 1u + 6 + 6 + 6 + 1);
  const std::string out = shell("octave --no-gui --norc -q --eval \"load('" + (dir / "run.mat").string() +
                                "'); printf('size %d %d %d\\n', size(X)); printf('%.17g\\n', t(end), X(end,2,3), X(end,1,2), J_E(end));"
                                " printf('%s %d\\n', run.solver, run.steps);\"");
  EXPECT_THAT(out, HasSubstr("size 5 2 3"));
  std::istringstream values(out.substr(out.find('\n') + 1));
  double t, x23, x12, j;
  values >> t >> x23 >> x12 >> j;
  EXPECT_EQ(t, row[0]);
  EXPECT_EQ(x23, row[1 + 5]);  // X(2,3) is the 6th column-major element
  EXPECT_EQ(x12, row[1 + 2]);  // X(1,2) is the 3rd
  EXPECT_EQ(j, row.back());
  EXPECT_THAT(out, HasSubstr("ode4 10000"));
}

std::pair<uint32_t, uint32_t> png_size(const std::string& bytes) {
  EXPECT_EQ(bytes.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  auto be32 = [&](size_t at) {
    return (uint32_t(uint8_t(bytes[at])) << 24) | (uint32_t(uint8_t(bytes[at + 1])) << 16) | (uint32_t(uint8_t(bytes[at + 2])) << 8) |
           uint32_t(uint8_t(bytes[at + 3]));
  };
  return {be32(16), be32(20)};
}

TEST(Plot, RunWritesAPngOfOnePanelPerSignal) {
  auto png = (scratch_directory("plot") / "run.png").string();
  auto r = run_cli("run " + source_path("diagrams/inverse_terminal.tdl") + " --stop 1 --log-step 0.01 -q --logy --plot " + png);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string bytes = slurp(png);
  auto [w, h] = png_size(bytes);
  EXPECT_EQ(w, 1000u);
  EXPECT_EQ(h, 4u * 260 + 30);  // X, X_true, E, J_E, and a title
  EXPECT_GT(bytes.size(), 20000u);  // not an empty image
}

TEST(Plot, PlotCommandWritesAnSvgFromACsv) {
  auto dir = scratch_directory("plot-svg");
  ASSERT_EQ(run_cli("run " + source_path("diagrams/inverse_asymptotic.tdl") + " --stop 1 --log-step 0.01 -q --out " + (dir / "r.csv").string()).exit_code, 0);
  auto r = run_cli("plot " + (dir / "r.csv").string() + " --out " + (dir / "r.svg").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string svg = slurp((dir / "r.svg").string());
  EXPECT_THAT(svg, HasSubstr("<svg"));
  EXPECT_THAT(svg, HasSubstr("width=\"1000\""));
  EXPECT_THAT(svg, HasSubstr("X(2,1)"));  // legends with element indices
  EXPECT_EQ(run_cli("plot " + (dir / "r.csv").string() + " --out " + (dir / "r.gif").string()).exit_code, 1);
}

// On a log scale the tick labels are powers of ten with raised exponents (gnuplot's enhanced
// text), while the names stay as written: J_E is not J with a subscript E.
TEST(Plot, LogScaleTicksAreRaisedExponentsAndNamesStayVerbatim) {
  auto svg_path = (scratch_directory("plot-logy") / "r.svg").string();
  auto r = run_cli("run " + source_path("diagrams/inverse_terminal.tdl") + " --stop 1 --log-step 0.01 -q --logy --plot " + svg_path);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string svg = slurp(svg_path);
  EXPECT_EQ(svg.find("10^{"), std::string::npos);                      // no literal format
  EXPECT_THAT(svg, HasSubstr(">10</tspan>"));                           // the base
  EXPECT_THAT(svg, ::testing::ContainsRegex("dy=\"-[0-9.]+px\">-[0-9]+</tspan>"));  // a raised negative exponent
  EXPECT_THAT(svg, HasSubstr("|J_E|"));
  EXPECT_THAT(svg, HasSubstr("inverse_terminal.tdl"));
}

// The field's figure: J_E of a terminal run and of asymptotic runs (CSV and MAT) on one log
// axis, a legend entry per run; a signal a run does not log, or several runs without --signal,
// are refused with what to do.
TEST(Plot, OverlaysOneSignalOfSeveralRunsFromCsvAndMat) {
  auto dir = scratch_directory("plot-overlay");
  const std::string terminal = (dir / "terminal.csv").string(), asymptotic = (dir / "asymptotic.csv").string();
  const std::string rho8 = (dir / "rho8.mat").string(), rho10 = (dir / "rho10.mat").string();
  ASSERT_EQ(run_cli("run " + source_path("diagrams/inverse_terminal.tdl") + " --stop 1 --log-step 0.01 -q --out " + terminal).exit_code, 0);
  ASSERT_EQ(run_cli("run " + source_path("diagrams/inverse_asymptotic.tdl") + " --stop 1 --log-step 0.01 -q --out " + asymptotic).exit_code, 0);
  ASSERT_EQ(run_cli("run " + source_path("diagrams/inverse_asymptotic.tdl") + " --stop 1 --log-step 0.01 -q --set rho=8 --out " + rho8).exit_code, 0);
  ASSERT_EQ(run_cli("run " + source_path("diagrams/inverse_asymptotic.tdl") + " --stop 1 --log-step 0.01 -q --set rho=10 --out " + rho10).exit_code, 0);
  const std::string svg_path = (dir / "fig.svg").string();
  auto r = run_cli("plot " + terminal + " " + asymptotic + " " + rho8 + " " + rho10 + " --signal J_E --logy -o " + svg_path);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string svg = slurp(svg_path);
  for (const char* legend : {">terminal.csv<", ">asymptotic.csv<", ">rho8.mat<", ">rho10.mat<"}) EXPECT_THAT(svg, HasSubstr(legend));
  EXPECT_THAT(svg, HasSubstr("|J_E|"));
  EXPECT_EQ(svg.find("10^{"), std::string::npos);
  EXPECT_THAT(svg, ::testing::ContainsRegex("dy=\"-[0-9.]+px\">-[0-9]+</tspan>"));  // raised negative exponents
  // one coloured curve per run (gnuplot strokes each in its own rgb colour; axes are black or gray)
  std::set<std::string> colours;
  for (size_t at = svg.find("<path stroke='rgb("); at != std::string::npos; at = svg.find("<path stroke='rgb(", at + 1))
    colours.insert(svg.substr(at, svg.find('\'', at + 14) - at));
  EXPECT_EQ(colours.size(), 4u);
  auto missing = run_cli("plot " + terminal + " " + rho8 + " --signal J_X -o " + svg_path);
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_THAT(missing.err, HasSubstr("logs no signal 'J_X'; it logs X, X_true, E, J_E"));
  auto several = run_cli("plot " + terminal + " " + asymptotic + " -o " + svg_path);
  EXPECT_EQ(several.exit_code, 2);
  EXPECT_THAT(several.err, HasSubstr("give --signal NAME"));
}

// A run's JSON, MAT and CSV (beside it) say how it was made: terminus's version, the hash of the diagram's
// text with the files it uses, every parameter after --set; and lines added above a subsystem
// instance (a param, a signal) change no key (its blocks are named after the definition's first name).
TEST(Provenance, JsonAndMatRecordVersionHashAndParametersAndKeysStay) {
  auto dir = scratch_directory("provenance");
  std::filesystem::create_directories(dir / "lib");
  write_file(dir / "lib" / "znn.tdl", slurp(source_path("diagrams/lib/znn.tdl")));
  const std::string body = slurp(source_path("diagrams/inverse_terminal.tdl"));
  const auto a = write_file(dir / "a.tdl", body);
  const auto b = write_file(dir / "b.tdl", "param extra = 3\nw = extra*sin(t) + cos(2*t)\nlog w\n" + body);
  auto run_json = [&](const std::string& file) {
    auto r = run_cli("run " + file + " --stop 0.1 --set kappa=8 --json");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return nlohmann::json::parse(r.out);
  };
  const nlohmann::json ja = run_json(a), jb = run_json(b);
  EXPECT_EQ(ja["provenance"]["parameters"]["kappa"], 8.0);
  EXPECT_EQ(ja["provenance"]["parameters"]["delta"], 0.5);
  EXPECT_EQ(ja["provenance"]["terminus_version"], "0.1.0");
  EXPECT_THAT(ja["provenance"]["diagram_hash"].template get<std::string>(), ::testing::MatchesRegex("fnv1a64:[0-9a-f]{16}"));
  EXPECT_NE(ja["provenance"]["diagram_hash"], jb["provenance"]["diagram_hash"]);
  EXPECT_EQ(ja["solver"]["name"], "ode4");
  std::vector<std::string> keys_a, keys_b;
  for (const auto& [k, v] : ja["blocks"].items()) keys_a.push_back(k);
  for (const auto& [k, v] : jb["blocks"].items()) keys_b.push_back(k);
  EXPECT_EQ(keys_a, keys_b);
  EXPECT_NE(std::find(keys_a.begin(), keys_a.end(), "X/J"), keys_a.end());
  // the hash covers the used file: the same diagram over a changed library hashes otherwise
  write_file(dir / "lib" / "znn.tdl", slurp(source_path("diagrams/lib/znn.tdl")) + "# changed\n");
  EXPECT_NE(run_json(a)["provenance"]["diagram_hash"], ja["provenance"]["diagram_hash"]);
  const std::string mat = (dir / "a.mat").string();
  ASSERT_EQ(run_cli("run " + a + " --stop 0.1 --set kappa=8 -q --out " + mat).exit_code, 0);
  const std::string out = shell("octave --no-gui --norc -q --eval \"load('" + mat +
                                "'); printf('%g %g %s %s\\n', parameters.kappa, parameters.delta, run.terminus_version, run.diagram_hash);\"");
  EXPECT_THAT(out, HasSubstr("8 0.5 0.1.0 fnv1a64:"));
  // A CSV stays plain (its header first) with its summary beside it, in FILE.csv.json.
  const std::string csv = (dir / "a.csv").string();
  ASSERT_EQ(run_cli("run " + a + " --stop 0.1 --set kappa=8 -q --out " + csv).exit_code, 0);
  EXPECT_EQ(slurp(csv).substr(0, 2), "t,");
  const auto sidecar = nlohmann::json::parse(slurp(csv + ".json"));
  EXPECT_EQ(sidecar["provenance"]["parameters"]["kappa"], 8.0);
  EXPECT_EQ(sidecar["provenance"]["diagram_hash"], run_json(a)["provenance"]["diagram_hash"]);  // (of the changed library)
  EXPECT_EQ(sidecar["solver"]["step"], 1e-4);
}

TEST(Graphviz, DotRendersTheGraphWithoutWarningsWithSubsystemClusters) {
  auto dir = scratch_directory("dot");
  ASSERT_EQ(std::system(("\"" + std::string(TERMINUS_CLI) + "\" graph " + source_path("diagrams/puma560_rmp.tdl") + " > " + (dir / "g.dot").string()).c_str()), 0);
  const std::string messages = shell("dot -Tsvg " + (dir / "g.dot").string() + " -o " + (dir / "g.svg").string());
  EXPECT_EQ(messages, "");
  const std::string svg = slurp((dir / "g.svg").string());
  EXPECT_THAT(svg, HasSubstr("<svg"));
  EXPECT_THAT(svg, HasSubstr("cluster"));
  EXPECT_THAT(slurp((dir / "g.dot").string()), HasSubstr("subgraph cluster_0"));
}

TEST(Progress, ShownOnATerminalAndNotOtherwise) {
  const std::string run = "\"" + std::string(TERMINUS_CLI) + "\" run " + source_path("diagrams/inverse_terminal.tdl") + " --stop 400 --log-step 1";  // over a second
  const std::string on_terminal = shell("script -qfec '" + run + "' /dev/null");  // a pseudo-terminal
  EXPECT_THAT(on_terminal, HasSubstr("steps/s"));
  EXPECT_THAT(on_terminal, HasSubstr("% "));
  EXPECT_THAT(on_terminal, HasSubstr("s left"));
  auto piped = run_cli("run " + source_path("diagrams/inverse_terminal.tdl") + " --stop 3 --log-step 1");
  EXPECT_EQ(piped.err, "");
  const std::string quiet = shell("script -qfec '" + run + " --quiet' /dev/null");
  EXPECT_THAT(quiet, ::testing::Not(HasSubstr("steps/s")));
}

TEST(Sweep, RunsTheCartesianProductAndMatchesSingleRuns) {
  auto dir = scratch_directory("sweep");
  const std::string prefix = (dir / "table").string();
  auto r = run_cli("sweep " + source_path("diagrams/inverse_terminal.tdl") + " --set kappa=5,8 --set delta=0.5,0.3 --jobs 2 --out " + prefix);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("| kappa | delta |"));
  std::istringstream csv(slurp(prefix + ".csv"));
  std::string header, line;
  std::getline(csv, header);
  EXPECT_THAT(header, HasSubstr("kappa,delta,|X|(end)"));
  EXPECT_THAT(slurp(prefix + ".md"), HasSubstr("|---|"));
  int rows = 0;
  while (std::getline(csv, line)) {
    ++rows;
    std::vector<std::string> cells;
    std::istringstream in(line);
    for (std::string c; std::getline(in, c, ',');) cells.push_back(c);
    // the same case alone: identical final |E|
    auto single = run_cli("run " + source_path("diagrams/inverse_terminal.tdl") + " --json --set kappa=" + cells[0] + " --set delta=" + cells[1]);
    auto j = nlohmann::json::parse(single.out);
    EXPECT_EQ(std::stod(cells[4]), j["signals"]["E"]["norm"].get<double>()) << line;
    EXPECT_EQ(cells.back(), "completed");
  }
  EXPECT_EQ(rows, 4);
}

// A job array's way: each shard runs alone (--shard i/3) and --merge 3 gives the whole sweep's
// table, every field but the wall times equal to one run of all of it; a shard missing or of
// another sweep is an error naming the file.
TEST(Sweep, ShardsRunApartMergeIntoTheWholeTable) {
  auto dir = scratch_directory("shards");
  const std::string file = source_path("diagrams/inverse_terminal.tdl"), sets = " --set kappa=5,8,10 --set delta=0.5,0.3 -q";
  ASSERT_EQ(run_cli("sweep " + file + sets + " --out " + (dir / "whole").string()).exit_code, 0);
  for (int i = 1; i <= 3; ++i) {
    auto r = run_cli("sweep " + file + sets + " --shard " + std::to_string(i) + "/3 --out " + (dir / "part").string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  EXPECT_THAT(slurp((dir / "part.shard-2-of-3.csv").string()), ::testing::StartsWith("case,kappa,delta,"));
  auto merged = run_cli("sweep " + file + sets + " --merge 3 --out " + (dir / "part").string());
  ASSERT_EQ(merged.exit_code, 0) << merged.err;
  auto without_wall = [](const std::string& table) {
    std::istringstream in(table);
    std::string line, out;
    size_t wall = 0;
    for (bool header = true; std::getline(in, line); header = false) {
      std::vector<std::string> cells;
      std::istringstream fields(line);
      for (std::string c; std::getline(fields, c, ',');) cells.push_back(c);
      if (header) wall = static_cast<size_t>(std::find(cells.begin(), cells.end(), "wall_s") - cells.begin());
      cells.erase(cells.begin() + static_cast<long>(wall));
      for (const auto& c : cells) out += c + ",";
      out += "\n";
    }
    return out;
  };
  const std::string whole = without_wall(slurp((dir / "whole.csv").string()));
  EXPECT_EQ(without_wall(slurp((dir / "part.csv").string())), whole);
  EXPECT_EQ(std::count(whole.begin(), whole.end(), '\n'), 7);
  auto other = run_cli("sweep " + file + " --set kappa=5,8,11 --set delta=0.5,0.3 -q --merge 3 --out " + (dir / "part").string());
  EXPECT_EQ(other.exit_code, 2);
  EXPECT_THAT(other.err, HasSubstr("has kappa = 10, where this sweep's has kappa = 11: a shard of another sweep"));
  std::filesystem::remove(dir / "part.shard-3-of-3.csv");
  auto missing = run_cli("sweep " + file + sets + " --merge 3 --out " + (dir / "part").string());
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_THAT(missing.err, HasSubstr("part.shard-3-of-3.csv: cannot read this shard"));
  EXPECT_THAT(run_cli("sweep " + file + sets + " --shard 4/3").err, HasSubstr("--shard 4/3: expected i/n with 1 <= i <= n"));
}

}  // namespace
