// The solver base (start, evaluation, Hermite dense output, the step control every method
// shares) and the solver registry. No method is named here: each registers itself.
#include "core/solvers/solver.hpp"

#include "core/error.hpp"
#include "core/operating_point.hpp"
#include "core/settings.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace terminus {

SolverStats& SolverStats::operator+=(const SolverStats& more) {
  steps += more.steps;
  rejected_steps += more.rejected_steps;
  trial_faults += more.trial_faults;
  derivative_evaluations += more.derivative_evaluations;
  jacobian_evaluations += more.jacobian_evaluations;
  newton_iterations += more.newton_iterations;
  factorisations += more.factorisations;
  factorisation_seconds += more.factorisation_seconds;
  return *this;
}

void Solver::start(OdeSystem& system, double t0, const Vector& x0, double t_end) {
  system_ = &system;
  begin(t0, x0, t_end);
  f_.resize(x0.size());
  evaluate(t0, x_, f_);
  if (keeps_previous_point()) f_previous_ = f_;
}

void Solver::begin(double t0, const Vector& x0, double t_end) {
  stats_ = {};
  step_index_ = 0;
  t_ = t_previous_ = t_start_ = t0;
  t_end_ = t_end;
  x_ = x0;
  if (keeps_previous_point()) x_previous_ = x0;
}

void Solver::evaluate(double t, const Vector& x, Vector& xdot) {
  ++stats_.derivative_evaluations;
  system_->derivatives(t, x, xdot);
}

void Solver::evaluate_unchecked(double t, const Vector& x, Vector& xdot) {
  ++stats_.derivative_evaluations;
  system_->derivatives_unchecked(t, x, xdot);
}

void Solver::check_step_budget() const {
  if (options_.max_steps > 0 && stats_.steps + stats_.rejected_steps >= options_.max_steps)
    throw SimulationError(t_, "the maximum number of steps (" + std::to_string(options_.max_steps) + ") was reached before the stop time");
}

double Solver::next_grid_time() const {
  // The grid point after t: from t itself, since a step may have ended off the grid (at a sample
  // hit or a reset), and one at most 1e-9 steps ahead is t's own.
  const double h = options_.step;
  double index = std::floor((t_ - t_start_) / h + 1e-9) + 1;
  if (t_start_ + index * h <= t_ + 1e-9 * h) ++index;
  const double t_next = t_start_ + index * h;
  return t_next >= t_end_ - 1e-9 * h ? t_end_ : t_next;
}

void Solver::resume(const Vector& x, double t_end) {
  x_ = x;
  if (keeps_previous_point()) x_previous_ = x;
  t_previous_ = t_;
  t_end_ = t_end;
  evaluate(t_, x_, f_);
  if (keeps_previous_point()) f_previous_ = f_;
}

void operating_point(StateArchive& a, SolverStats& s) {
  a("steps", s.steps);
  a("rejected_steps", s.rejected_steps);
  a("derivative_evaluations", s.derivative_evaluations);
  a("jacobian_evaluations", s.jacobian_evaluations);
  a("newton_iterations", s.newton_iterations);
  a("factorisations", s.factorisations);
  a("factorisation_seconds", s.factorisation_seconds);
  a("trial_faults", s.trial_faults);
}

void Solver::operating_point(StateArchive& a) {
  a.part("solver " + name());
  a("initial_step", options_.initial_step);
  terminus::operating_point(a, stats_);
  a("t", t_);
  a("t_previous", t_previous_);
  a("t_end", t_end_);
  a("t_start", t_start_);
  a("step_index", step_index_);
  a("x", x_);
  a("x_previous", x_previous_);
  a("f", f_);
  a("f_previous", f_previous_);
}

double Solver::largest_step() const { return options_.max_step > 0 ? options_.max_step : (t_end_ - t_start_) / 10; }

Solver::Trial Solver::trial_step(double h, const std::string& why) const {
  Trial trial{std::min(h, largest_step()), false};
  if (t_ + 1.1 * trial.h >= t_end_) trial = {t_end_ - t_, true};
  const double min_step = std::max(options_.min_step, 16 * std::numeric_limits<double>::epsilon() * std::abs(t_));
  if (trial.h < min_step && !trial.last) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "step size %.3g fell below the minimum %.3g: the solution may be singular here, or the tolerances too tight",
                  trial.h, min_step);
    throw SimulationError(t_, buf + why);
  }
  return trial;
}

// Cubic Hermite interpolation between the last two points, from x and f at both.
void Solver::interpolate(double t, Vector& x) const {
  if (!keeps_previous_point()) throw std::logic_error("solver " + name() + ": interpolate() without the previous point (keep_previous_point)");
  const double h = t_ - t_previous_;
  if (h <= 0) {
    x = x_;
    return;
  }
  const double s = (t - t_previous_) / h;
  const double h00 = (1 + 2 * s) * (1 - s) * (1 - s), h10 = s * (1 - s) * (1 - s);
  const double h01 = s * s * (3 - 2 * s), h11 = s * s * (s - 1);
  x = h00 * x_previous_ + (h10 * h) * f_previous_ + h01 * x_ + (h11 * h) * f_;
}

// ---- the registry -----------------------------------------------------------------------

SolverRegistry& SolverRegistry::instance() {
  static SolverRegistry registry;
  return registry;
}

void SolverRegistry::add(SolverInfo info) {
  if (find(info.name)) throw std::logic_error("solver '" + info.name + "' registered twice");
  for (const auto& s : info.settings) {
    const Setting* setting = find_setting(s);
    if (!setting || !setting->solver_option)
      throw std::logic_error("solver '" + info.name + "' lists '" + s + "', which is not a solver setting");
  }
  entries_.push_back(std::make_unique<SolverInfo>(std::move(info)));
}

const SolverInfo* SolverRegistry::find(const std::string& name) const {
  for (const auto& e : entries_)
    if (e->name == name) return e.get();
  return nullptr;
}

namespace {
// Digits compare as numbers: ode8 before ode23.
bool natural_less(const std::string& a, const std::string& b) {
  size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (std::isdigit(static_cast<unsigned char>(a[i])) && std::isdigit(static_cast<unsigned char>(b[j]))) {
      size_t i_end = i, j_end = j;
      while (i_end < a.size() && std::isdigit(static_cast<unsigned char>(a[i_end]))) ++i_end;
      while (j_end < b.size() && std::isdigit(static_cast<unsigned char>(b[j_end]))) ++j_end;
      const std::string x = a.substr(i, i_end - i), y = b.substr(j, j_end - j);
      if (x.size() != y.size()) return x.size() < y.size();
      if (x != y) return x < y;
      i = i_end;
      j = j_end;
    } else {
      if (a[i] != b[j]) return a[i] < b[j];
      ++i;
      ++j;
    }
  }
  return a.size() - i < b.size() - j;
}
}  // namespace

std::vector<const SolverInfo*> SolverRegistry::all() const {
  std::vector<const SolverInfo*> out;
  for (const auto& e : entries_) out.push_back(e.get());
  std::sort(out.begin(), out.end(), [](const SolverInfo* a, const SolverInfo* b) { return natural_less(a->name, b->name); });
  return out;
}

std::vector<std::string> solver_names() {
  std::vector<std::string> names;
  for (const SolverInfo* s : SolverRegistry::instance().all()) names.push_back(s->name);
  return names;
}

const SolverInfo& solver_info(const std::string& name) {
  if (const SolverInfo* s = SolverRegistry::instance().find(name)) return *s;
  std::string list;
  for (const auto& n : solver_names()) list += (list.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown solver '" + name + "'; known solvers: " + list);
}

std::unique_ptr<Solver> make_solver(const std::string& name, const SolverOptions& options) {
  const SolverInfo& info = solver_info(name);
  SimulationSettings settings;
  settings.solver = name;
  settings.solver_options = options;
  for (const auto& s : info.settings) {
    const Setting& setting = *find_setting(s);
    const std::string why = setting_violation(setting, setting.get(settings));
    if (!why.empty()) throw std::invalid_argument(std::string(setting.name) + " " + why);
  }
  return info.create(info, options);
}

}  // namespace terminus
