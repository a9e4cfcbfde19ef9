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

std::string csv_header(const std::vector<LogChannel>& channels) {
  std::string header = "t";
  for (const auto& c : channels)
    for (const auto& n : column_names(c)) header += ',' + csv_field(n);
  return header + '\n';
}

namespace {

void append_number(std::string& row, double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  row.append(buf, r.ptr);
}

// t,v1,v2,...\n: every value in the shortest text that reads back as the same double.
void append_row(std::string& row, double t, const std::vector<const double*>& values, const std::vector<size_t>& sizes) {
  append_number(row, t);
  for (size_t i = 0; i < values.size(); ++i)
    for (size_t k = 0; k < sizes[i]; ++k) {
      row += ',';
      append_number(row, values[i][k]);
    }
  row += '\n';
}

std::vector<size_t> sample_sizes(const std::vector<LogChannel>& channels) {
  std::vector<size_t> sizes;
  for (const auto& c : channels) sizes.push_back(static_cast<size_t>(c.shape.size()));
  return sizes;
}

}  // namespace

void write_csv(std::ostream& out, const SimulationLog& log) {
  out << csv_header(log.channels);
  const std::vector<size_t> sizes = sample_sizes(log.channels);
  std::vector<const double*> values(sizes.size());
  std::string row;
  for (size_t k = 0; k < log.times.size(); ++k) {
    for (size_t i = 0; i < values.size(); ++i) values[i] = log.channels[i].values.data() + k * sizes[i];
    row.clear();
    append_row(row, log.times[k], values, sizes);
    out << row;
  }
}

void CsvFileSink::begin(const std::vector<LogChannel>& channels) {
  file_.open(path_);
  sizes_ = sample_sizes(channels);
  batch_ = csv_header(channels);
  flush();
}

void CsvFileSink::write(double t, const std::vector<const double*>& values) {
  append_row(batch_, t, values, sizes_);
  if (batch_.size() >= (1u << 20) || std::chrono::steady_clock::now() - flushed_ >= std::chrono::seconds(1)) flush();
}

void CsvFileSink::finish(const RunSummary&) {
  if (!file_.is_open()) return;
  flush();
  file_.close();
}

void CsvFileSink::flush() {
  flushed_ = std::chrono::steady_clock::now();
  file_.write(batch_);
  batch_.clear();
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
