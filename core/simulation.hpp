// Running a compiled diagram: the solver loop, logging on steps or on a grid, faults,
// interrupts, and the run's summary.
#pragma once

#include "core/compiled_diagram.hpp"
#include "core/settings.hpp"
#include "core/solvers/solver.hpp"

#include <atomic>
#include <functional>
#include <string>
#include <vector>

namespace terminus {

// The values of one logged signal at every logged time, each sample column-major.
struct LogChannel {
  std::string name;
  Shape shape;
  SignalRef signal;
  std::vector<double> values;  // samples * shape.size()

  Index samples() const { return shape.size() == 0 ? 0 : static_cast<Index>(values.size()) / shape.size(); }
  // The sample at index i as a matrix.
  Matrix sample(Index i) const;
};

struct SimulationLog {
  std::vector<double> times;
  std::vector<LogChannel> channels;
  const LogChannel* find(const std::string& name) const;
};

enum class RunStatus { completed, failed, interrupted };
const char* to_string(RunStatus s);

struct RunSummary {
  RunStatus status = RunStatus::completed;
  std::string message;  // why a run failed or stopped
  double end_time = 0;  // the time reached
  SolverStats stats;
  long output_evaluations = 0;  // evaluations for logging between steps (dense output)
  double wall_seconds = 0;
  std::string jacobian;  // implicit solvers: "exact", or "finite differences: why"
};

class Simulation {
 public:
  Simulation(CompiledDiagram& diagram, SimulationSettings settings);

  // Runs from start to stop. A numerical fault ends the run with status failed;
  // what was logged up to then is kept. Setting *interrupt stops it after the current step.
  // progress, if given, is called after every accepted step with the time reached.
  RunSummary run(const std::atomic<bool>* interrupt = nullptr, const std::function<void(double)>& progress = {});

  const SimulationLog& log() const { return log_; }
  const SimulationSettings& settings() const { return settings_; }

 private:
  void record(double t);
  void log_step_points(Solver& solver);

  CompiledDiagram& diagram_;
  SimulationSettings settings_;
  SimulationLog log_;
  std::vector<const Signal*> sources_;  // the buffer of each logged signal
  Matrix sparse_scratch_;               // a sparse signal's value, dense, while it is recorded
  long next_grid_index_ = 0;
  long output_evaluations_ = 0;
  Vector x_grid_, xdot_scratch_, x_reset_;
  SolverStats restarted_;  // of the solver runs before the last restart
};

}  // namespace terminus
