// MAT-file output (libmatio, MATLAB level 5) for Octave and MATLAB users.
#pragma once

#include "core/simulation.hpp"

#include <string>

namespace terminus {

// Writes t (T x 1), one T x m x n array per logged signal (its name made a valid MATLAB
// identifier: der(X) becomes der_X), and a struct `run` with the settings, the status and
// the statistics. Atomic: the file is complete or absent.
void write_mat_file(const std::string& path, const SimulationLog& log, const SimulationSettings& settings,
                    const RunSummary& summary);

// "der(X)" -> "der_X", "2x" -> "x_2x": a valid, unique-enough MATLAB variable name.
std::string matlab_identifier(const std::string& name);

}  // namespace terminus
