// Running a compiled diagram: the solver loop, logging on steps or on a grid, faults,
// interrupts, and the run's summary.
#pragma once

#include "core/compiled_diagram.hpp"
#include "core/log.hpp"
#include "core/settings.hpp"
#include "core/solvers/solver.hpp"

#include <atomic>
#include <functional>
#include <string>
#include <vector>

namespace terminus {

enum class RunStatus { completed, failed, interrupted };
const char* to_string(RunStatus s);

struct RunSummary {
  RunStatus status = RunStatus::completed;
  std::string message;  // why a run failed or stopped
  double end_time = 0;  // the time reached
  SolverStats stats;
  long output_evaluations = 0;  // evaluations for logging between steps (dense output)
  long logged_samples = 0;      // samples sent to the log (and to every sink)
  // Algebraic constraints (core/algebraic_solve.hpp): their unknowns, and the Newton
  // iterations that solved them inside the evaluations (each iteration one more evaluation).
  long algebraic_unknowns = 0;
  long algebraic_iterations = 0;
  double wall_seconds = 0;
  std::string jacobian;  // implicit solvers: "exact", or "finite differences: why"
};

class Simulation {
 public:
  Simulation(CompiledDiagram& diagram, SimulationSettings settings);

  // Runs from start to stop. A numerical fault ends the run with status failed;
  // what was logged up to then is kept, and every sink is finished. Setting *interrupt stops it after the current step.
  // progress, if given, is called after every accepted step with the time reached.
  RunSummary run(const std::atomic<bool>* interrupt = nullptr, const std::function<void(double)>& progress = {});

  // Sends every sample, as it is logged, to sink (which must outlive the runs), in the order added.
  void add_sink(LogSink& sink) { sinks_.push_back(&sink); }
  // What log() keeps: every sample (the default), or the last only.
  void keep(KeptSamples kept) { kept_ = kept; }
  const SimulationLog& log() const { return log_; }
  const SimulationSettings& settings() const { return settings_; }

 private:
  void record(double t);
  void log_step_points(Solver& solver);

  CompiledDiagram& diagram_;
  SimulationSettings settings_;
  SimulationLog log_;
  void reserve_log(Solver& solver);

  std::vector<const Signal*> sources_;  // the buffer of each logged signal
  std::vector<Matrix> dense_copies_;    // [channel]: a sparse signal's value, dense, while it is recorded
  std::vector<const double*> sample_;   // [channel]: the values of the sample being recorded
  std::vector<LogSink*> sinks_;
  KeptSamples kept_ = KeptSamples::every;
  long next_grid_index_ = 0;
  long logged_samples_ = 0;
  long output_evaluations_ = 0;
  Vector x_grid_, xdot_scratch_, x_reset_;
  SolverStats restarted_;  // of the solver runs before the last restart
};

}  // namespace terminus
