// CSV output of a run's log: header t,"X(1,1)","X(2,1)",... — 1-based and column-major as in
// MATLAB, names holding a comma quoted as CSV requires.
#pragma once

#include "core/simulation.hpp"

#include <ostream>
#include <string>
#include <vector>

namespace terminus {

// Column names of a channel: "J" for a scalar, "y(1)".. for a column vector, "X(1,1)".. otherwise.
std::vector<std::string> column_names(const LogChannel& channel);

void write_csv(std::ostream& out, const SimulationLog& log);
// Atomically: the file is complete or absent.
void write_csv_file(const std::string& path, const SimulationLog& log);

// The column names of a CSV file's header, honouring quotes ("X(1,2)" is one name).
// Throws std::runtime_error if the file cannot be read.
std::vector<std::string> read_csv_header(const std::string& path);

// Shortest text that reads back as the same double.
std::string format_number(double v);

}  // namespace terminus
