// CSV output of a run's log: header t,"X(1,1)","X(2,1)",... — 1-based and column-major as in
// MATLAB, names holding a comma quoted as CSV requires.
#pragma once

#include "core/log.hpp"
#include "core/output/line_writer.hpp"

#include <chrono>
#include <ostream>
#include <string>
#include <vector>

namespace terminus {

// Column names of a channel: "J" for a scalar, "y(1)".. for a column vector, "X(1,1)".. otherwise.
std::vector<std::string> column_names(const LogChannel& channel);

void write_csv(std::ostream& out, const SimulationLog& log);
// The header line, newline included: t,"X(1,1)",...
std::string csv_header(const std::vector<LogChannel>& channels);

// Streams a run's samples to a CSV file as they are logged (Simulink's To File): the header at
// begin(), then rows, sent in batches of about 1 MB and at least once a second through a
// LineWriter, so the file only ever holds whole rows: the run killed at any point leaves every
// row sent before. Memory holds one batch; the file can be read while the run goes. A run that
// fails or is interrupted keeps its rows, as the in-memory log does.
class CsvFileSink final : public LogSink {
 public:
  explicit CsvFileSink(std::string path) : path_(std::move(path)) {}

  void begin(const std::vector<LogChannel>& channels) override;  // creates or truncates the file
  void write(double t, const std::vector<const double*>& values) override;
  void finish(const RunSummary& summary) override;
  const std::string& path() const { return path_; }

 private:
  void flush();

  std::string path_;
  LineWriter file_;
  std::string batch_;
  std::vector<size_t> sizes_;  // [channel] values per sample
  std::chrono::steady_clock::time_point flushed_;
};

// Atomically: the file is complete or absent.
void write_csv_file(const std::string& path, const SimulationLog& log);

// The column names of a CSV file's header, honouring quotes ("X(1,2)" is one name).
// Throws std::runtime_error if the file cannot be read.
std::vector<std::string> read_csv_header(const std::string& path);

// Shortest text that reads back as the same double.
std::string format_number(double v);

}  // namespace terminus
