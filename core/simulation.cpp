#include "core/simulation.hpp"

#include "core/diagram_implicit_system.hpp"
#include "core/error.hpp"
#include "core/operating_point.hpp"
#include "core/sample_hits.hpp"
#include "core/zero_crossing_detector.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <new>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace terminus {

namespace {

// The diagram as an ODE right-hand side; a non-finite derivative is a fault that
// names the first block whose output went bad.
class DiagramSystem : public OdeSystem {
 public:
  explicit DiagramSystem(CompiledDiagram& d) : d_(d) {}
  void derivatives(double t, const Vector& x, Vector& xdot) override {
    derivatives_unchecked(t, x, xdot);
    if (!all_finite(xdot)) not_finite(t);
  }
  void derivatives_unchecked(double t, const Vector& x, Vector& xdot) override { d_.evaluate_derivatives(t, x.data(), xdot.data()); }
  void not_finite(double t) override { d_.non_finite_fault(t); }

 private:
  CompiledDiagram& d_;
};

}  // namespace

const char* to_string(RunStatus s) {
  switch (s) {
    case RunStatus::completed: return "completed";
    case RunStatus::failed: return "failed";
    case RunStatus::interrupted: return "interrupted";
    case RunStatus::paused: return "paused";
  }
  return "unknown";
}

Simulation::Simulation(CompiledDiagram& diagram, SimulationSettings settings)
    : diagram_(diagram), settings_(std::move(settings)) {
  validate(settings_);
  std::vector<std::string> stateful;
  for (int b : diagram_.stateful_blocks()) stateful.push_back(diagram_.describe_block(b));
  check_per_state_sizes(settings_, diagram_.state_size(), stateful);
  // Each discrete rate's hits must be distinct instants in floating point over the run, and countable.
  const double reach = std::max({1.0, std::abs(settings_.start), std::abs(settings_.stop)});
  for (int b = 0; b < diagram_.diagram().size(); ++b) {
    const SampleTime& rate = diagram_.diagram().block(b).block->declared_sample_time();  // where the rate is given
    if (!rate.is_discrete()) continue;
    if (rate.period() < 64 * std::numeric_limits<double>::epsilon() * reach || (settings_.stop - settings_.start) / rate.period() > 1e15) {
      char text[200];
      std::snprintf(text, sizeof text, "the sample time %s is too short for a run to t = %g: its hits would not be distinct times", rate.str().c_str(),
                    settings_.stop);
      throw std::invalid_argument(diagram_.describe_block(b) + ": " + text);
    }
  }
  for (const auto& l : diagram_.diagram().logs()) {
    log_.channels.push_back({l.name, diagram_.shape(l.signal), l.signal, {}});
    sources_.push_back(&diagram_.signal(l.signal));
  }
  dense_copies_.resize(sources_.size());
  sample_.resize(sources_.size());
}

Simulation::~Simulation() = default;

SimulationLog Simulation::take_log() {
  SimulationLog taken = std::move(log_);
  log_ = {};
  for (const LogChannel& c : taken.channels) log_.channels.push_back({c.name, c.shape, c.signal, {}});
  return taken;
}

void Simulation::record(double t) {
  for (size_t i = 0; i < sources_.size(); ++i) {
    const Signal& s = *sources_[i];
    if (s.shape.sparse) dense_copies_[i] = s.sparse;
    sample_[i] = s.shape.sparse ? dense_copies_[i].data() : s.value().data();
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

// Logs the grid points up to `to` not logged yet: those before it from the solver's dense output
// (without continuous states, solver is null and the discrete signals hold), the one at `to`
// from the signals as they are; with through_end false, only those before `to` (a sample hit
// there is about to change the held signals).
void Simulation::log_grid(double to, bool through_end, Solver* solver) {
  // A grid point this close to `to` is `to` (relative to the interval, so that a log step longer
  // than the run still logs the stop time, and only it).
  const double tolerance = 1e-9 * std::min(settings_.log_step, settings_.stop - settings_.start);
  while (next_grid_index_ >= 0) {
    double tg = settings_.start + static_cast<double>(next_grid_index_) * settings_.log_step;
    if (tg > settings_.stop - tolerance) tg = settings_.stop;
    if (tg > to + tolerance) break;
    if (tg >= to - tolerance) {
      if (!through_end) break;
      if (overwritten_) {
        diagram_.evaluate(to, solver ? solver->state().data() : nullptr, xdot_scratch_.data());
        ++output_evaluations_;
        overwritten_ = false;
      }
      record(to);
    } else {
      if (solver) solver->interpolate(tg, x_grid_);
      diagram_.evaluate(tg, solver ? x_grid_.data() : nullptr, xdot_scratch_.data());
      ++output_evaluations_;
      overwritten_ = true;
      record(tg);
    }
    next_grid_index_ = tg == settings_.stop ? -1 : next_grid_index_ + 1;
  }
}

// The last step passed a zero crossing: it is bracketed on the dense output, and the step taken
// again from its start to the bracket's right end, where the blocks switch.
bool Simulation::locate_zero_crossing(Solver& solver, const std::function<void(double, const Vector&, double)>& restart) {
  const double t1 = solver.time();
  auto c = crossings_->locate(solver.previous_time(), t1, [&](double t, Vector& g) {
    solver.interpolate(t, x_grid_);
    diagram_.evaluate(t, x_grid_.data(), xdot_scratch_.data());
    ++output_evaluations_;
    overwritten_ = true;
    diagram_.zero_crossings(g);
  });
  if (c && c->right < t1) {  // the step again, to the crossing
    const Vector x0 = solver.previous_state();
    restart(solver.previous_time(), x0, c->right);
    while (!solver.done()) solver.step();
  } else if (overwritten_) {  // the signals belong to the step's end again
    diagram_.evaluate(t1, solver.state().data(), xdot_scratch_.data());
  }
  overwritten_ = false;
  return c.has_value();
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
  overwritten_ = false;

  SolverOptions options = settings_.solver_options;
  // MATLAB's largest step, a tenth of the run: the run's, not the stretch to the next sample hit.
  if (options.max_step <= 0) options.max_step = (settings_.stop - settings_.start) / 10;
  diagram_.absolute_tolerances(options.atol, options.state_atol);  // the run's per state, and an integrator's own
  std::unique_ptr<Solver> solver = make_solver(settings_.solver, options);
  DiagramSystem system(diagram_);
  // An implicit solver integrates the diagram's implicit system, built once for the run.
  auto* implicit_solver = dynamic_cast<ImplicitSolver*>(solver.get());
  std::unique_ptr<DiagramImplicitSystem> implicit;
  if (implicit_solver) implicit = std::make_unique<DiagramImplicitSystem>(diagram_);
  auto start = [&](double t, const Vector& x, double t_end) {
    if (implicit_solver)
      implicit_solver->start(*implicit, t, x, t_end);
    else
      solver->start(system, t, x, t_end);
  };

  const std::vector<SampleTime>& rates = diagram_.discrete_rates();
  SampleHits hits_of(rates, settings_.start);
  auto segment_end = [&] { return std::min(settings_.stop, hits_of.next()); };
  const std::vector<char> every_rate(rates.size(), 1);
  // Without continuous states, a diagram with discrete rates steps from hit to hit (Simulink's
  // discrete solver); the solver is not stepped.
  const bool integrating = diagram_.state_size() > 0 || rates.empty();
  Solver* const stepped = integrating ? solver.get() : nullptr;  // whose dense output the log reads
  const Index crossings = diagram_.zero_crossing_count();
  crossings_ = std::make_unique<ZeroCrossingDetector>(diagram_);
  const bool locating = crossings > 0 && settings_.zero_crossings && solver->adaptive() && integrating;
  diagram_.hold_modes(locating);
  auto restart_to = [&](double t0, const Vector& x0, double t_end) {
    restarted_ += solver->stats();
    solver->set_initial_step(t_end - t0);
    start(t0, x0, t_end);
    solver->set_initial_step(options.initial_step);
  };

  Vector x0;
  diagram_.initial_state(x0);
  x_grid_.resize(x0.size());
  xdot_scratch_.resize(x0.size());
  // The signals lent the state or dx/dt (core/shared_buffers.cpp) take their values back before
  // the solver's vectors go: the log and the caller read them after the run.
  struct OwnBuffersAtExit {
    CompiledDiagram& diagram;
    ~OwnBuffersAtExit() { diagram.own_buffers(); }
  } own_buffers_at_exit{diagram_};

  reserve_log(*solver);

  double t = settings_.start, t_reached = settings_.start;
  long hits = 0, located = 0, stepped_over = 0;
  bool sinks_begun = false;

  // ---- operating points: the run's own part of one, then the solver's and the diagram's --------
  const bool saving = !points_.save.empty();
  // A fixed-step run reads no dense output where every log point is a step's end (the steps
  // stopped at no sample hit, no zero crossing located) and no operating point is saved or
  // restored: its solver then keeps no previous point and steps in place.
  const double steps_per_log = settings_.log_step / settings_.solver_options.step;
  const bool logs_at_steps = settings_.log_step <= 0 || settings_.log_step >= settings_.stop - settings_.start ||
                             (steps_per_log >= 1 && std::abs(steps_per_log - std::round(steps_per_log)) <= 1e-9 * steps_per_log);
  solver->keep_previous_point(!logs_at_steps || !rates.empty() || locating || saving || !points_.resume.empty());
  double saved_stop = settings_.stop;  // restoring: the saved run's
  auto run_state = [&](StateArchive& a) {
    a.part("run");
    for (const auto& [name, value] : points_.identity) a.require(name.c_str(), value);
    a.require("solver", settings_.solver);
    // Every setting but the stop time: a run may go on past the saved run's stop (Simulink's
    // operating point, resumed with a later stop time).
    for (const Setting& setting : settings_table())
      if (std::string(setting.name) != "stop") a.require(setting.name, exact_text(setting.value(settings_)));
    a("stop", saved_stop);
    a("t", t);
    a("t_reached", t_reached);
    a("sample_hits", hits);
    a("zero_crossings_located", located);
    a("zero_crossings_stepped_over", stepped_over);
    a("next_grid_index", next_grid_index_);
    a("logged_samples", logged_samples_);
    a("output_evaluations", output_evaluations_);
    a("overwritten", overwritten_);
    terminus::operating_point(a, restarted_);
    hits_of.operating_point(a);
    crossings_->operating_point(a);
    std::vector<int> own = implicit ? implicit->own_coordinates() : std::vector<int>{};
    a("own_coordinates", own);
    if (a.restoring() && implicit) implicit->keep_own_coordinates(own);
  };
  auto rest_of_state = [&](StateArchive& a) {
    solver->operating_point(a);
    diagram_.operating_point(a);
    a.part("implicit system");
    if (implicit) implicit->operating_point(a);
    a.finish();
  };
  auto last_save = std::chrono::steady_clock::now();
  auto save_state = [&] {
    StateArchive a;
    Vector x = solver->state();
    double t_end = solver->end_time();
    run_state(a);
    a("solver_state", x);
    a("solver_end", t_end);
    rest_of_state(a);
    try {
      write_operating_point(points_.save, a);
    } catch (const std::runtime_error& e) {  // the run ends there, its outputs whole
      throw SimulationError(t, std::string("cannot save the state: ") + e.what());
    }
    last_save = std::chrono::steady_clock::now();
    ++summary.states_saved;
    summary.last_saved_at = t;
  };

  try {
    diagram_.reset();
    if (!points_.resume.empty()) {
      // The run goes on from the saved point: the solver is started there and then given its
      // saved state, the blocks theirs, and the signals their values; nothing is logged at it
      // (the saved run logged it).
      StateArchive a = read_operating_point(points_.resume);
      run_state(a);
      Vector x;
      double t_end = 0;
      a("solver_state", x);
      a("solver_end", t_end);
      if (x.size() != diagram_.state_size()) throw OperatingPointError("the state file does not belong to this run: another state size");
      if (settings_.stop < t) {
        char text[160];
        std::snprintf(text, sizeof text, "the state file's run is at t = %.17g, past this run's stop time %.17g", t, settings_.stop);
        throw OperatingPointError(text);
      }
      start(t, x, t_end);
      rest_of_state(a);
      if (saved_stop != settings_.stop) {  // on to this run's stop, and its log grid with it
        // A hit at the saved run's stop: the solver goes on from it as the longer run's did there.
        if (integrating && t == saved_stop && hits_of.last_hit() == t) {
          solver->resume(solver->state(), segment_end());
          diagram_.complete_outputs();
        } else {
          solver->set_end_time(segment_end());
        }
        if (settings_.log_step > 0 && next_grid_index_ < 0)
          next_grid_index_ = static_cast<long>(std::floor((t - settings_.start) / settings_.log_step + 1e-9)) + 1;
      }
      summary.resumed_from = t;
      x0 = Vector();
      for (LogSink* sink : sinks_) sink->begin(log_.channels);
      sinks_begun = true;
    } else {
      // Every discrete block's outputs from its initial state, and the updates of the hits at the start.
      if (!rates.empty()) {
        hits += hits_of.take(t);
        diagram_.sample_hit(t, x0.data(), every_rate, hits_of.due());
      }
      start(t, x0, segment_end());
      x0 = Vector();  // the solver holds its own copy
      // The outputs are created once the run has started: a run refused at its start (radau5
      // without the memory it needs, a fault at t0) leaves no file behind.
      for (LogSink* sink : sinks_) sink->begin(log_.channels);
      sinks_begun = true;
      diagram_.complete_outputs();
      diagram_.major_step();
      record(t);
      if (crossings > 0) crossings_->remember();
    }
    // From here on an interrupt stops the run inside a step; when its state is to be saved, at
    // the end of the step (an accepted step's state).
    if (!saving) diagram_.watch_interrupt(interrupt);
    while (t < settings_.stop) {
      if (interrupt && interrupt->load(std::memory_order_relaxed)) {
        summary.status = RunStatus::interrupted;
        summary.message = "interrupted at t = " + std::to_string(t);
        if (saving) save_state();
        break;
      }
      if (t >= points_.pause_at) {
        summary.status = RunStatus::paused;
        summary.message = "paused at t = " + std::to_string(t);
        if (saving) save_state();
        break;
      }
      if (saving && points_.save_every > 0 &&
          std::chrono::duration<double>(std::chrono::steady_clock::now() - last_save).count() >= points_.save_every)
        save_state();
      bool switched = false;
      if (integrating) {
        solver->step();
        t = t_reached = solver->time();
        diagram_.complete_outputs();  // the solver's last evaluation was at its new point
        overwritten_ = false;
        if (crossings > 0) {
          if (locating) {
            switched = locate_zero_crossing(*solver, restart_to);
            if (switched) {
              t = t_reached = solver->time();
              diagram_.complete_outputs();
              ++located;
            }
          } else {
            // Blocks switch at the step's end, where they see the crossing: the solver resumes there.
            const long passed = crossings_->crossed_since_remembered();
            stepped_over += passed;
            switched = passed > 0;
          }
        }
      } else {
        t = t_reached = segment_end();
      }
      const bool hit = t == hits_of.next();
      if (!integrating && !hit) {  // the stop time, between hits: the continuous signals there
        if (settings_.log_step > 0) log_grid(t, false, nullptr);
        diagram_.evaluate(t, nullptr, xdot_scratch_.data());
        overwritten_ = false;
      }
      if (hit) {
        // Grid points before the hit see the values held until it; then every rate due updates.
        if (settings_.log_step > 0) log_grid(t, false, stepped);
        hits_of.take(t);
        ++hits;
        diagram_.sample_hit(t, integrating ? solver->state().data() : nullptr, hits_of.due(), hits_of.due());
        overwritten_ = false;
      }
      diagram_.major_step();  // where blocks switch, and integrators reset
      bool reset = false;
      if (diagram_.may_reset_states()) {
        x_reset_ = solver->state();
        reset = diagram_.apply_state_resets(x_reset_);
      }
      if (integrating && t < settings_.stop && (hit || reset || switched)) {
        // The system changed at t: the solver continues from there, from the reset state if one was.
        if (settings_.log_step > 0) log_grid(t, false, stepped);  // from the dense output, before it is gone
        solver->resume(reset ? x_reset_ : solver->state(), segment_end());
        diagram_.complete_outputs();
        overwritten_ = false;
        if (reset || switched) diagram_.major_step();
      }
      const std::string stop = diagram_.stop_requested();
      if (crossings > 0 && !overwritten_) crossings_->remember();  // before log points overwrite the signals
      if (settings_.log_step > 0) log_grid(t, true, stepped);
      else record(t);
      if (!stop.empty()) {
        summary.stopped_by = stop;
        summary.message = "stopped at t = " + std::to_string(t) + " by " + stop;
        break;
      }
      if (progress) progress(t);
    }
    if (saving && summary.status == RunStatus::completed) save_state();  // the final state, from which a longer run may go on
  } catch (const SimulationError& e) {
    summary.status = RunStatus::failed;
    summary.message = e.what();
    summary.failed_block = e.block();
    t_reached = e.time();
  } catch (const RunInterrupted&) {  // inside a step: the last accepted point is where it stopped
    summary.status = RunStatus::interrupted;
    summary.message = "interrupted at t = " + std::to_string(t);
    t_reached = t;
  }
  diagram_.watch_interrupt(nullptr);
  summary.end_time = t_reached;
  summary.stats = solver->stats();
  summary.stats += restarted_;
  summary.sample_hits = hits;
  summary.zero_crossings_located = located;
  summary.zero_crossings_stepped_over = stepped_over;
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
