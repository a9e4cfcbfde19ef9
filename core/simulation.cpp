#include "core/simulation.hpp"

#include "core/diagram_implicit_system.hpp"
#include "core/error.hpp"

#include <algorithm>
#include <chrono>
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
  total.derivative_evaluations += more.derivative_evaluations;
  total.jacobian_evaluations += more.jacobian_evaluations;
  total.newton_iterations += more.newton_iterations;
  total.factorisations += more.factorisations;
}

const char* to_string(RunStatus s) {
  switch (s) {
    case RunStatus::completed: return "completed";
    case RunStatus::failed: return "failed";
    case RunStatus::interrupted: return "interrupted";
  }
  return "unknown";
}

Matrix LogChannel::sample(Index i) const {
  return Eigen::Map<const Matrix>(values.data() + i * shape.size(), shape.rows, shape.cols);
}

const LogChannel* SimulationLog::find(const std::string& name) const {
  for (const auto& c : channels)
    if (c.name == name) return &c;
  return nullptr;
}

Simulation::Simulation(CompiledDiagram& diagram, SimulationSettings settings)
    : diagram_(diagram), settings_(std::move(settings)) {
  validate(settings_);
  for (const auto& l : diagram_.diagram().logs()) {
    log_.channels.push_back({l.name, diagram_.shape(l.signal), l.signal, {}});
    sources_.push_back(&diagram_.signal(l.signal));
  }
}

void Simulation::record(double t) {
  log_.times.push_back(t);
  for (size_t i = 0; i < log_.channels.size(); ++i) {
    const Signal& s = *sources_[i];
    const double* values = s.dense.data();
    if (s.shape.sparse) {
      sparse_scratch_ = s.sparse;
      values = sparse_scratch_.data();
    }
    auto& out = log_.channels[i].values;
    out.insert(out.end(), values, values + s.shape.size());
  }
}

// Logs every grid point in (previous_time, time] of the last step: points inside the
// step from the solver's dense output, a point at the step's end from the signals as they are.
void Simulation::log_step_points(Solver& solver) {
  const double t1 = solver.time();
  const double tolerance = 1e-9 * settings_.log_step;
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
  next_grid_index_ = 1;
  restarted_ = {};

  std::unique_ptr<Solver> solver = make_solver(settings_.solver, settings_.solver_options);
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
  x_grid_.resize(x0.size());
  xdot_scratch_.resize(x0.size());

  // Reserve the log for the expected number of samples, so recording rarely reallocates.
  const double span = settings_.stop - settings_.start;
  double expected = settings_.log_step > 0 ? span / settings_.log_step
                                            : (solver->adaptive() ? 1000.0 : span / settings_.solver_options.step);
  const size_t samples = static_cast<size_t>(std::min(expected + 2, 1e7));
  log_.times.reserve(samples);
  for (auto& c : log_.channels) c.values.reserve(samples * static_cast<size_t>(c.shape.size()));

  double t_reached = settings_.start;
  try {
    diagram_.reset();
    start(settings_.start, x0);
    diagram_.complete_outputs();
    diagram_.major_step();
    record(settings_.start);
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
      x_reset_ = solver->state();
      if (diagram_.apply_state_resets(x_reset_)) {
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
  }
  summary.end_time = t_reached;
  summary.stats = solver->stats();
  accumulate(summary.stats, restarted_);
  summary.output_evaluations = output_evaluations_;
  summary.jacobian = solver->jacobian_method();
  summary.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - clock_start).count();
  return summary;
}

}  // namespace terminus
