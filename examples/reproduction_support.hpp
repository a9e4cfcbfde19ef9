// Shared by the reproduction programs: CSV column numbers for gnuplot, and the
// command-line convention (exit 2 for a bad diagram, 1 for a failed run).
#pragma once

#include "core/error.hpp"
#include "core/output/csv_writer.hpp"

#include <cstdio>
#include <exception>
#include <map>
#include <string>

namespace terminus {

// Column numbers (1-based, for gnuplot's `using`) of every name in a CSV's header.
inline std::map<std::string, int> columns(const std::string& csv) {
  std::map<std::string, int> out;
  int k = 0;
  for (const auto& name : read_csv_header(csv)) out[name] = ++k;
  return out;
}

// Runs a reproduction, reporting errors as the terminus command does.
template <class Body>
int run_reproduction(Body&& body) {
  try {
    body();
  } catch (const DiagramError& e) {
    std::fputs(e.format().c_str(), stderr);
    return exit_bad_input;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return exit_simulation_failed;
  }
  return exit_success;
}

}  // namespace terminus
