#include "core/output/csv_writer.hpp"

#include "core/output/atomic_file.hpp"

#include <charconv>
#include <fstream>
#include <stdexcept>

namespace terminus {

std::string format_number(double v) {
  char buf[32];
  auto result = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, result.ptr);
}

std::vector<std::string> column_names(const LogChannel& c) {
  std::vector<std::string> names;
  if (c.shape.is_scalar()) return {c.name};
  for (Index j = 0; j < c.shape.cols; ++j)
    for (Index i = 0; i < c.shape.rows; ++i)
      names.push_back(c.shape.cols == 1 ? c.name + "(" + std::to_string(i + 1) + ")"
                                        : c.name + "(" + std::to_string(i + 1) + "," + std::to_string(j + 1) + ")");
  return names;
}

// A header field with a comma, X(1,2), is quoted so that CSV readers keep it whole.
static std::string csv_field(const std::string& name) {
  if (name.find_first_of(",\"") == std::string::npos) return name;
  std::string quoted = "\"";
  for (char c : name) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return quoted + "\"";
}

void write_csv(std::ostream& out, const SimulationLog& log) {
  out << "t";
  for (const auto& c : log.channels)
    for (const auto& n : column_names(c)) out << ',' << csv_field(n);
  out << '\n';
  char buf[32];
  for (size_t i = 0; i < log.times.size(); ++i) {
    auto r = std::to_chars(buf, buf + sizeof buf, log.times[i]);
    out.write(buf, r.ptr - buf);
    for (const auto& c : log.channels) {
      const size_t n = static_cast<size_t>(c.shape.size());
      for (size_t k = 0; k < n; ++k) {
        out.put(',');
        r = std::to_chars(buf, buf + sizeof buf, c.values[i * n + k]);
        out.write(buf, r.ptr - buf);
      }
    }
    out.put('\n');
  }
}

std::vector<std::string> read_csv_header(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read '" + path + "'");
  std::string header;
  std::getline(in, header);
  std::vector<std::string> fields;
  std::string field;
  bool quoted = false;
  for (char ch : header + ",") {
    if (ch == '"') {
      quoted = !quoted;
    } else if (ch == ',' && !quoted) {
      fields.push_back(field);
      field.clear();
    } else if (ch != '\r') {
      field += ch;
    }
  }
  return fields;
}

void write_csv_file(const std::string& path, const SimulationLog& log) {
  write_file_atomically(path, [&](std::ostream& out) { write_csv(out, log); });
}

}  // namespace terminus
