// The machine-readable summary of a run (`terminus run --json`).
#pragma once

#include "core/provenance.hpp"
#include "core/simulation.hpp"

#include <nlohmann/json.hpp>

#include <string>

namespace terminus {

// Solver, settings, statistics, wall time, status, and for each logged signal its
// shape, final value (rows of the matrix) and Frobenius norm.
// With the compiled diagram, also each block's own statistics (e.g. factorisations), and
// "settling_times": for each error monitor, the measured settling time beside the
// predicted one (eq. (18) for the terminal activation, from the actual |E(0)|).
// With a provenance, "provenance": terminus's version, the diagram's hash and every parameter.
nlohmann::json run_summary_json(const std::string& diagram_name, const SimulationSettings& settings,
                                const RunSummary& summary, const SimulationLog& log,
                                const CompiledDiagram* compiled = nullptr, const Provenance* provenance = nullptr);

}  // namespace terminus
