// Running a compiled diagram: the solver loop, logging on steps or on a grid, faults,
// interrupts, and the run's summary.
#pragma once

#include "core/compiled_diagram.hpp"
#include "core/log.hpp"
#include "core/settings.hpp"
#include "core/solvers/solver.hpp"

#include <atomic>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace terminus {

class ZeroCrossingDetector;

// paused: stopped where it was asked to (OperatingPoints::pause_at), its state saved.
enum class RunStatus { completed, failed, interrupted, paused };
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
  // Sample times: the instants at which one or more discrete rates hit.
  long sample_hits = 0;
  // Zero crossings: located by an adaptive solver (each ends a step), or, by a fixed-step solver
  // or with zero_crossings = off, seen only after the step that passed them.
  long zero_crossings_located = 0;
  long zero_crossings_stepped_over = 0;
  std::string stopped_by;  // the block that ended the run early (stop_when), and why
  std::string failed_block;  // a failed run: the name of the block its fault names, where one does
  double wall_seconds = 0;
  std::string jacobian;  // implicit solvers: "exact", or "finite differences: why"
  // Operating points: the time the run resumed from (NaN: it started at the start), and the
  // states it saved.
  double resumed_from = std::numeric_limits<double>::quiet_NaN();
  long states_saved = 0;
  double last_saved_at = std::numeric_limits<double>::quiet_NaN();
};

// Saving and resuming a run's operating point (core/operating_point.hpp), as Simulink's
// SaveOperatingPoint / LoadInitialState: the whole state at an accepted step, from which a run
// in a new process goes on bitwise as the saved one would have.
struct OperatingPoints {
  std::string save;         // written at the run's end (completed, paused, interrupted), "": not saved
  double save_every = 0;    // > 0: also at the first step ending this many seconds of wall time after the last save
  double pause_at = std::numeric_limits<double>::infinity();  // the run pauses at the first step ending at or after it
  std::string resume;       // the run goes on from this file's point; "": from the start
  // What identifies the diagram and its parameters (the caller's: the file's hash, each parameter's
  // value), each a (name, value) that a resumed run must match; the settings are added to it.
  std::vector<std::pair<std::string, std::string>> identity;
};

class Simulation {
 public:
  Simulation(CompiledDiagram& diagram, SimulationSettings settings);
  ~Simulation();

  // Runs from start to stop. A numerical fault ends the run with status failed;
  // what was logged up to then is kept, and every sink is finished. Setting *interrupt stops it after the current step.
  // progress, if given, is called after every accepted step with the time reached.
  RunSummary run(const std::atomic<bool>* interrupt = nullptr, const std::function<void(double)>& progress = {});

  // Sends every sample, as it is logged, to sink (which must outlive the runs), in the order added.
  void add_sink(LogSink& sink) { sinks_.push_back(&sink); }
  // Where the run saves its state and what it resumes from. With a file to save to, an interrupt
  // takes effect at the end of the step under way (not inside it), so that what is saved is an
  // accepted step's state.
  void operating_points(OperatingPoints points) { points_ = std::move(points); }
  // What log() keeps: every sample (the default), or the last only.
  void keep(KeptSamples kept) { kept_ = kept; }
  const SimulationLog& log() const { return log_; }
  // The log moved out, after a run, instead of copied; the simulation keeps its channels, empty.
  SimulationLog take_log();
  const SimulationSettings& settings() const { return settings_; }

 private:
  void record(double t);
  // Logs the grid points up to `to` not logged yet (core/simulation.cpp).
  void log_grid(double to, bool through_end, Solver* solver);
  // With a zero crossing in the last step: locates it and takes the step again to just past it.
  bool locate_zero_crossing(Solver& solver, const std::function<void(double, const Vector&, double)>& restart);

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
  std::unique_ptr<ZeroCrossingDetector> crossings_;  // for the run under way
  bool overwritten_ = false;            // the signals hold a log point's values, not the step end's
  SolverStats restarted_;  // of the solver runs before the last restart
  OperatingPoints points_;
};

}  // namespace terminus
