// A parameter sweep: every combination of the values given for some parameters, each run on
// its own compiled copy of the diagram, and the table of their results. Whatever runs the
// cases (`terminus sweep`: each in a process of its own, core/cli/sweep_processes) runs each
// with run_sweep_case and tabulates them here.
#pragma once

#include "core/language/front_end.hpp"

#include <atomic>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace terminus {

struct SweepAxis {
  std::string name;
  std::vector<std::string> values;  // as expressions of the language
};

// "rho=5,8,10" -> rho and its values; commas inside brackets or parentheses belong to a value.
// Throws UsageError without a name or an '='.
SweepAxis sweep_axis(const std::string& set);

struct SweepCase {
  std::vector<std::pair<std::string, std::string>> params;  // one value per axis, in axis order
  std::string status, message;
  std::vector<std::pair<std::string, double>> final_norms, settling_times, predicted_times;
  long steps = 0;
  double wall = 0;
};

// Every combination, the last axis varying fastest.
std::vector<SweepCase> sweep_cases(const std::vector<SweepAxis>& axes);

// The diagram with a case's parameters, its settings as the run wants them.
using SweepLoader = std::function<language::LoadedDiagram(const std::vector<std::pair<std::string, std::string>>& params)>;

// Runs one case to its end (or until *interrupt), keeping only what the table reports.
void run_sweep_case(SweepCase& c, const SweepLoader& load, const std::atomic<bool>* interrupt);

struct SweepTable {
  std::string csv;       // every digit, to read back
  std::string markdown;  // six significant digits, to read
  bool all_completed = true;
};
SweepTable sweep_table(const std::vector<SweepAxis>& axes, const std::vector<SweepCase>& cases);

// ---- job arrays: a sweep split into shards run apart, then merged --------------------------
// Shard i of n (1 <= i <= n) holds the cases whose index k has k mod n = i - 1 (round robin, so
// each shard gets a share of every part of the grid).
bool in_shard(size_t case_index, int shard, int shards);
// The table of some cases (run), as CSV with a first column `case`, their index among all the
// sweep's cases: what a shard writes, and what a process that ran one case sends (MPI).
std::string sweep_rows_csv(const std::vector<SweepAxis>& axes, const std::vector<SweepCase>& cases, const std::vector<size_t>& index);
// Those of shard i of n.
std::string sweep_shard_csv(const std::vector<SweepAxis>& axes, const std::vector<SweepCase>& cases, int shard, int shards);
// Reads such a table (from `source`, for errors) into the sweep's cases, marking each one read in
// `read`. Throws UsageError for a table of another sweep (other parameters or values), a case
// given twice, or a malformed line.
void read_sweep_shard(const std::string& text, const std::string& source, std::vector<SweepCase>& cases, std::vector<char>& read);

}  // namespace terminus
