#include "core/sweep.hpp"

#include "core/block.hpp"
#include "core/compiled_diagram.hpp"
#include "core/error.hpp"
#include "core/output/csv_writer.hpp"
#include "core/simulation.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

namespace terminus {

SweepAxis sweep_axis(const std::string& set) {
  auto eq = set.find('=');
  if (eq == std::string::npos || eq == 0) throw UsageError("--set " + set + ": expected NAME=VALUE[,VALUE...]");
  SweepAxis axis{set.substr(0, eq), {}};
  std::string value;
  int depth = 0;
  for (char ch : set.substr(eq + 1)) {
    if (ch == '[' || ch == '(') ++depth;
    if (ch == ']' || ch == ')') --depth;
    if (ch == ',' && depth == 0) {
      axis.values.push_back(value);
      value.clear();
    } else {
      value += ch;
    }
  }
  axis.values.push_back(value);
  return axis;
}

std::vector<SweepCase> sweep_cases(const std::vector<SweepAxis>& axes) {
  std::vector<SweepCase> cases(1);
  for (const auto& [name, values] : axes) {
    std::vector<SweepCase> next;
    for (const auto& c : cases)
      for (const auto& v : values) {
        SweepCase n = c;
        n.params.push_back({name, v});
        next.push_back(n);
      }
    cases = next;
  }
  return cases;
}

void run_sweep_case(SweepCase& c, const SweepLoader& load, const std::atomic<bool>* interrupt) {
  auto loaded = load(c.params);
  auto compiled = compile(std::move(loaded.diagram), loaded.settings.compile);
  Simulation sim(*compiled, loaded.settings);
  sim.keep(KeptSamples::last);
  RunSummary r = sim.run(interrupt);
  c.status = to_string(r.status);
  c.message = r.message;
  c.steps = r.stats.steps;
  c.wall = r.wall_seconds;
  for (const auto& ch : sim.log().channels)
    if (ch.samples() > 0) c.final_norms.push_back({ch.name, ch.sample(ch.samples() - 1).norm()});
  const Diagram& diagram = compiled->diagram();
  for (int b = 0; b < diagram.size(); ++b)
    for (const auto& stat : diagram.block(b).block->statistics())
      if (stat.name == settling_statistics::measured) c.settling_times.push_back({diagram.user_name(b), stat.value});
      else if (stat.name == settling_statistics::predicted) c.predicted_times.push_back({diagram.user_name(b), stat.value});
}

namespace {

// The value of `name` in a case's list, NaN where the case has none (a case that failed before
// logging, or was killed).
double value_of(const std::vector<std::pair<std::string, double>>& values, const std::string& name) {
  for (const auto& [n, v] : values)
    if (n == name) return v;
  return std::nan("");
}

// The columns of a list: those of the first case that has any.
std::vector<std::string> names_of(const std::vector<SweepCase>& cases, std::vector<std::pair<std::string, double>> SweepCase::*list) {
  std::vector<std::string> names;
  for (const auto& c : cases)
    if (!(c.*list).empty()) {
      for (const auto& [name, v] : c.*list) names.push_back(name);
      break;
    }
  return names;
}

}  // namespace

SweepTable sweep_table(const std::vector<SweepAxis>& axes, const std::vector<SweepCase>& cases) {
  const std::vector<std::string> norms = names_of(cases, &SweepCase::final_norms), settling = names_of(cases, &SweepCase::settling_times),
                                 predicted = names_of(cases, &SweepCase::predicted_times);
  std::vector<std::string> header;
  for (const auto& [name, values] : axes) header.push_back(name);
  for (const auto& name : norms) header.push_back("|" + name + "|(end)");
  for (const auto& name : settling) header.push_back("settling " + name);
  for (const auto& name : predicted) header.push_back("predicted " + name);
  header.insert(header.end(), {"steps", "wall_s", "status"});
  auto csv_field = [](const std::string& f) { return f.find_first_of(",\"") == std::string::npos ? f : "\"" + f + "\""; };
  std::ostringstream csv, md;
  for (size_t k = 0; k < header.size(); ++k) {
    csv << (k ? "," : "") << csv_field(header[k]);
    md << "| " << header[k] << " ";
  }
  csv << "\n";
  md << "|\n";
  for (size_t k = 0; k < header.size(); ++k) md << "|---";
  md << "|\n";
  SweepTable table;
  for (const auto& c : cases) {
    std::vector<std::string> row, readable;
    auto number = [&](double v) {
      row.push_back(format_number(v));
      char text[32];
      std::snprintf(text, sizeof text, "%.6g", v);
      readable.push_back(text);
    };
    auto word = [&](const std::string& w) {
      row.push_back(w);
      readable.push_back(w);
    };
    for (const auto& [name, v] : c.params) word(v);
    for (const auto& name : norms) number(value_of(c.final_norms, name));
    for (const auto& name : settling) number(value_of(c.settling_times, name));
    for (const auto& name : predicted) number(value_of(c.predicted_times, name));
    word(std::to_string(c.steps));
    number(c.wall);
    word(c.status);
    table.all_completed = table.all_completed && c.status == "completed";
    for (size_t k = 0; k < row.size(); ++k) {
      csv << (k ? "," : "") << csv_field(row[k]);
      md << "| " << readable[k] << " ";
    }
    csv << "\n";
    md << "|\n";
  }
  table.csv = csv.str();
  table.markdown = md.str();
  return table;
}

bool in_shard(size_t case_index, int shard, int shards) { return static_cast<int>(case_index % static_cast<size_t>(shards)) == shard - 1; }

std::string sweep_rows_csv(const std::vector<SweepAxis>& axes, const std::vector<SweepCase>& cases, const std::vector<size_t>& index) {
  std::vector<SweepCase> chosen;
  for (size_t k : index) chosen.push_back(cases[k]);
  const std::string table = sweep_table(axes, chosen).csv;
  std::istringstream lines(table);
  std::string line, out;
  for (size_t row = 0; std::getline(lines, line); ++row) out += (row == 0 ? std::string("case") : std::to_string(index[row - 1])) + "," + line + "\n";
  return out;
}

std::string sweep_shard_csv(const std::vector<SweepAxis>& axes, const std::vector<SweepCase>& cases, int shard, int shards) {
  std::vector<size_t> index;
  for (size_t k = 0; k < cases.size(); ++k)
    if (in_shard(k, shard, shards)) index.push_back(k);
  return sweep_rows_csv(axes, cases, index);
}

namespace {

// The fields of a CSV line, as sweep_table quotes them.
std::vector<std::string> csv_fields(const std::string& line) {
  std::vector<std::string> fields(1);
  bool quoted = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char ch = line[i];
    if (quoted) {
      if (ch == '"' && i + 1 < line.size() && line[i + 1] == '"') fields.back() += '"', ++i;
      else if (ch == '"') quoted = false;
      else fields.back() += ch;
    } else if (ch == '"') {
      quoted = true;
    } else if (ch == ',') {
      fields.emplace_back();
    } else {
      fields.back() += ch;
    }
  }
  return fields;
}

double number_in(const std::string& field, const std::string& where) {
  size_t used = 0;
  double v = 0;
  try {
    v = std::stod(field, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != field.size()) throw UsageError(where + ": '" + field + "' is not a number");
  return v;
}

}  // namespace

void read_sweep_shard(const std::string& text, const std::string& source, std::vector<SweepCase>& cases, std::vector<char>& read) {
  std::istringstream lines(text);
  std::string line;
  if (!std::getline(lines, line)) throw UsageError(source + ": empty, not a sweep's shard");
  const std::vector<std::string> header = csv_fields(line);
  if (header.empty() || header[0] != "case" || header.size() < 4 || header[header.size() - 3] != "steps")
    throw UsageError(source + ":1: not a sweep's shard (its header is not case, the parameters, ..., steps, wall_s, status)");
  const size_t axes = cases.empty() ? 0 : cases[0].params.size();
  for (size_t row = 2; std::getline(lines, line); ++row) {
    const std::string where = source + ":" + std::to_string(row);
    const std::vector<std::string> f = csv_fields(line);
    if (f.size() != header.size()) throw UsageError(where + ": " + std::to_string(f.size()) + " fields where the header has " + std::to_string(header.size()));
    const double k = number_in(f[0], where);
    if (!(k >= 0 && k < static_cast<double>(cases.size()) && k == std::floor(k)))
      throw UsageError(where + ": case " + f[0] + " is not one of this sweep's " + std::to_string(cases.size()));
    SweepCase& c = cases[static_cast<size_t>(k)];
    if (read[static_cast<size_t>(k)]) throw UsageError(where + ": case " + f[0] + " was read already, from another shard or line");
    for (size_t a = 0; a < axes; ++a)
      if (header[1 + a] != c.params[a].first || f[1 + a] != c.params[a].second)
        throw UsageError(where + ": case " + f[0] + " has " + header[1 + a] + " = " + f[1 + a] + ", where this sweep's has " + c.params[a].first +
                         " = " + c.params[a].second + ": a shard of another sweep");
    for (size_t j = 1 + axes; j + 3 < header.size(); ++j) {
      const std::string& h = header[j];
      const double v = number_in(f[j], where);
      if (h.size() > 6 && h.front() == '|' && h.compare(h.size() - 6, 6, "|(end)") == 0) c.final_norms.push_back({h.substr(1, h.size() - 7), v});
      else if (h.rfind("settling ", 0) == 0) c.settling_times.push_back({h.substr(9), v});
      else if (h.rfind("predicted ", 0) == 0) c.predicted_times.push_back({h.substr(10), v});
      else throw UsageError(source + ":1: column '" + h + "' is not one a sweep writes");
    }
    c.steps = static_cast<long>(number_in(f[f.size() - 3], where));
    c.wall = number_in(f[f.size() - 2], where);
    c.status = f.back();
    read[static_cast<size_t>(k)] = 1;
  }
}

}  // namespace terminus
