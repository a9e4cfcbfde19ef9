#include "core/simulation.hpp"

#include "core/diagram_implicit_system.hpp"
#include "core/error.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <new>
#include <cmath>
#include <stdexcept>

namespace terminus {

namespace {

// The diagram as an ODE right-hand side; a non-finite derivative is a fault that
// names the first block whose output went bad.
class DiagramSystem : public OdeSystem {
 public:
  explicit DiagramSystem(CompiledDiagram& d) : d_(d) {}
  void derivatives(double t, const Vector& x, Vector& xdot) override {
    d_.evaluate_derivatives(t, x.data(), xdot.data());
    if (!xdot.allFinite()) d_.non_finite_fault(t);
  }

 private:
  CompiledDiagram& d_;
};

}  // namespace

// Statistics of solver runs before a restart, added to the current one's.
static void accumulate(SolverStats& total, const SolverStats& more) {
  total.steps += more.steps;
  total.rejected_steps += more.rejected_steps;
  total.trial_faults += more.trial_faults;
  total.derivative_evaluations += more.derivative_evaluations;
  total.jacobian_evaluations += more.jacobian_evaluations;
  total.newton_iterations += more.newton_iterations;
  total.factorisations += more.factorisations;
  total.factorisation_seconds += more.factorisation_seconds;
}

const char* to_string(RunStatus s) {
  switch (s) {
    case RunStatus::completed: return "completed";
    case RunStatus::failed: return "failed";
    case RunStatus::interrupted: return "interrupted";
  }
  return "unknown";
}

Simulation::Simulation(CompiledDiagram& diagram, SimulationSettings settings)
    : diagram_(diagram), settings_(std::move(settings)) {
  validate(settings_);
  std::vector<std::string> stateful;
  for (int b : diagram_.stateful_blocks()) stateful.push_back(diagram_.describe_block(b));
  check_per_state_sizes(settings_, diagram_.state_size(), stateful);
  for (const auto& l : diagram_.diagram().logs()) {
    log_.channels.push_back({l.name, diagram_.shape(l.signal), l.signal, {}});
    sources_.push_back(&diagram_.signal(l.signal));
  }
  dense_copies_.resize(sources_.size());
  sample_.resize(sources_.size());
}

void Simulation::record(double t) {
  for (size_t i = 0; i < sources_.size(); ++i) {
    const Signal& s = *sources_[i];
    if (s.shape.sparse) dense_copies_[i] = s.sparse;
    sample_[i] = s.shape.sparse ? dense_copies_[i].data() : s.dense.data();
  }
  if (kept_ == KeptSamples::last) {
    log_.times.assign(1, t);
    for (size_t i = 0; i < sources_.size(); ++i)
      log_.channels[i].values.assign(sample_[i], sample_[i] + sources_[i]->shape.size());
  } else {
    try {
      log_.times.push_back(t);
      for (size_t i = 0; i < sources_.size(); ++i) {
        auto& out = log_.channels[i].values;
        out.insert(out.end(), sample_[i], sample_[i] + sources_[i]->shape.size());
      }
    } catch (const std::bad_alloc&) {
      double bytes = 8.0 * static_cast<double>(log_.times.capacity());
      for (const auto& c : log_.channels) bytes += 8.0 * static_cast<double>(c.values.capacity());
      char message[256];
      std::snprintf(message, sizeof message,
                    "out of memory for the log: it holds %zu samples (%.3g MB) and cannot grow; log fewer samples "
                    "(log_step) or stream them to a file (terminus run --out)",
                    log_.times.size(), bytes / 1e6);
      throw SimulationError(t, message);
    }
  }
  ++logged_samples_;
  for (LogSink* sink : sinks_) sink->write(t, sample_);
}

// Room in memory for the samples the run is expected to log, at most 64 MB of it up front.
void Simulation::reserve_log(Solver& solver) {
  if (kept_ == KeptSamples::last) return;
  const double span = settings_.stop - settings_.start;
  const double expected = settings_.log_step > 0 ? span / settings_.log_step
                                                 : (solver.adaptive() ? 1000.0 : span / settings_.solver_options.step);
  double bytes_per_sample = 8.0;
  for (const auto& c : log_.channels) bytes_per_sample += 8.0 * static_cast<double>(c.shape.size());
  const size_t samples = static_cast<size_t>(std::min(expected + 2, 64e6 / bytes_per_sample));
  log_.times.reserve(samples);
  for (auto& c : log_.channels) c.values.reserve(samples * static_cast<size_t>(c.shape.size()));
}

// Logs every grid point in (previous_time, time] of the last step: points inside the
// step from the solver's dense output, a point at the step's end from the signals as they are.
void Simulation::log_step_points(Solver& solver) {
  const double t1 = solver.time();
  // A grid point this close to the step's end is the step's end (relative to the interval,
  // so that a log step longer than the run still logs the stop time, and only it).
  const double tolerance = 1e-9 * std::min(settings_.log_step, settings_.stop - settings_.start);
  bool overwritten = false;
  while (next_grid_index_ >= 0) {
    double tg = settings_.start + static_cast<double>(next_grid_index_) * settings_.log_step;
    if (tg > settings_.stop - tolerance) tg = settings_.stop;
    if (tg > t1 + tolerance) return;
    if (tg >= t1 - tolerance) {
      if (overwritten) {
        diagram_.evaluate(t1, solver.state().data(), xdot_scratch_.data());
        ++output_evaluations_;
      }
      record(t1);
    } else {
      solver.interpolate(tg, x_grid_);
      diagram_.evaluate(tg, x_grid_.data(), xdot_scratch_.data());
      ++output_evaluations_;
      overwritten = true;
      record(tg);
    }
    next_grid_index_ = tg == settings_.stop ? -1 : next_grid_index_ + 1;
  }
}

RunSummary Simulation::run(const std::atomic<bool>* interrupt, const std::function<void(double)>& progress) {
  const auto clock_start = std::chrono::steady_clock::now();
  RunSummary summary;
  log_.times.clear();
  for (auto& c : log_.channels) c.values.clear();
  output_evaluations_ = 0;
  logged_samples_ = 0;
  next_grid_index_ = 1;
  restarted_ = {};

  SolverOptions options = settings_.solver_options;
  diagram_.absolute_tolerances(options.atol, options.state_atol);  // the run's per state, and an integrator's own
  std::unique_ptr<Solver> solver = make_solver(settings_.solver, options);
  DiagramSystem system(diagram_);
  // An implicit solver integrates the diagram's implicit system, built once for the run.
  auto* implicit_solver = dynamic_cast<ImplicitSolver*>(solver.get());
  std::unique_ptr<DiagramImplicitSystem> implicit;
  if (implicit_solver) implicit = std::make_unique<DiagramImplicitSystem>(diagram_);
  auto start = [&](double t, const Vector& x) {
    if (implicit_solver)
      implicit_solver->start(*implicit, t, x, settings_.stop);
    else
      solver->start(system, t, x, settings_.stop);
  };
  Vector x0;
  diagram_.initial_state(x0);
  if (settings_.log_step > 0) {  // grid points inside a step are evaluated from the dense output
    x_grid_.resize(x0.size());
    xdot_scratch_.resize(x0.size());
  }

  reserve_log(*solver);

  double t_reached = settings_.start;
  bool sinks_begun = false;
  try {
    diagram_.reset();
    start(settings_.start, x0);
    x0 = Vector();  // the solver holds its own copy
    // The outputs are created once the run has started: a run refused at its start (radau5
    // without the memory it needs, a fault at t0) leaves no file behind.
    for (LogSink* sink : sinks_) sink->begin(log_.channels);
    sinks_begun = true;
    diagram_.complete_outputs();
    diagram_.major_step();
    record(settings_.start);
    diagram_.watch_interrupt(interrupt);  // from here on an interrupt stops the run inside a step
    while (!solver->done()) {
      if (interrupt && interrupt->load(std::memory_order_relaxed)) {
        summary.status = RunStatus::interrupted;
        summary.message = "interrupted at t = " + std::to_string(solver->time());
        break;
      }
      solver->step();
      t_reached = solver->time();
      diagram_.complete_outputs();  // the solver's last evaluation was at its new point
      diagram_.major_step();
      bool reset = false;
      if (diagram_.may_reset_states()) {
        x_reset_ = solver->state();
        reset = diagram_.apply_state_resets(x_reset_);
      }
      if (reset) {
        // A block reset its state: log the step's end as it was, then restart from the new state.
        if (settings_.log_step > 0) log_step_points(*solver); else record(solver->time());
        accumulate(restarted_, solver->stats());
        start(solver->time(), x_reset_);
        diagram_.complete_outputs();
        diagram_.major_step();
        continue;
      }
      if (settings_.log_step > 0)
        log_step_points(*solver);
      else
        record(solver->time());
      if (progress) progress(solver->time());
    }
  } catch (const SimulationError& e) {
    summary.status = RunStatus::failed;
    summary.message = e.what();
    t_reached = e.time();
  } catch (const RunInterrupted&) {  // inside a step: the last accepted point is where it stopped
    summary.status = RunStatus::interrupted;
    summary.message = "interrupted at t = " + std::to_string(solver->time());
    t_reached = solver->time();
  }
  diagram_.watch_interrupt(nullptr);
  summary.end_time = t_reached;
  summary.stats = solver->stats();
  accumulate(summary.stats, restarted_);
  summary.output_evaluations = output_evaluations_;
  summary.algebraic_unknowns = diagram_.algebraic_unknowns();
  summary.algebraic_iterations = diagram_.algebraic_iterations();
  summary.logged_samples = logged_samples_;
  summary.jacobian = solver->jacobian_method();
  summary.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - clock_start).count();
  if (sinks_begun)
    for (LogSink* sink : sinks_) sink->finish(summary);
  return summary;
}

}  // namespace terminus
