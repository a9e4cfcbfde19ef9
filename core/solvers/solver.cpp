#include "core/solvers/solver.hpp"

#include "core/error.hpp"
#include "core/solvers/radau5.hpp"
#include "core/solvers/runge_kutta.hpp"

#include <cmath>
#include <stdexcept>

namespace terminus {

void Solver::start(OdeSystem& system, double t0, const Vector& x0, double t_end) {
  system_ = &system;
  stats_ = {};
  t_ = t_previous_ = t_start_ = t0;
  t_end_ = t_end;
  x_ = x0;
  x_previous_ = x0;
  f_.resize(x0.size());
  evaluate(t0, x_, f_);
  f_previous_ = f_;
}

void Solver::evaluate(double t, const Vector& x, Vector& xdot) {
  ++stats_.derivative_evaluations;
  system_->derivatives(t, x, xdot);
}

void Solver::check_step_budget() const {
  if (options_.max_steps > 0 && stats_.steps + stats_.rejected_steps >= options_.max_steps)
    throw SimulationError(t_, "the maximum number of steps (" + std::to_string(options_.max_steps) + ") was reached before the stop time");
}

// Cubic Hermite interpolation between the last two points, from x and f at both.
void Solver::interpolate(double t, Vector& x) const {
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

const std::vector<std::string>& solver_names() {
  static const std::vector<std::string> names{"ode1", "ode2", "ode3", "ode4", "ode5", "ode23", "ode45", "radau5", "radau5_fixed"};
  return names;
}

std::unique_ptr<Solver> make_solver(const std::string& name, const SolverOptions& options) {
  auto positive = [](double v, const char* what) {
    if (!(v > 0) || !std::isfinite(v)) throw std::invalid_argument(std::string(what) + " must be positive and finite");
  };
  const bool adaptive = name == "ode23" || name == "ode45" || name == "radau5";
  if (adaptive) {
    positive(options.rtol, "rtol");
    positive(options.atol, "atol");
    if (options.initial_step < 0 || options.max_step < 0 || options.min_step < 0)
      throw std::invalid_argument("step limits must not be negative");
  } else {
    positive(options.step, "step");
  }
  if (name == "ode1") return std::make_unique<RungeKuttaSolver>(name, euler_tableau(), false, options);
  if (name == "ode2") return std::make_unique<RungeKuttaSolver>(name, heun_tableau(), false, options);
  if (name == "ode3") return std::make_unique<RungeKuttaSolver>(name, bogacki_shampine_tableau(), false, options);
  if (name == "ode4") return std::make_unique<RungeKuttaSolver>(name, classic_rk4_tableau(), false, options);
  if (name == "ode5") return std::make_unique<RungeKuttaSolver>(name, dormand_prince_tableau(), false, options);
  if (name == "ode23") return std::make_unique<RungeKuttaSolver>(name, bogacki_shampine_tableau(), true, options);
  if (name == "ode45") return std::make_unique<RungeKuttaSolver>(name, dormand_prince_tableau(), true, options);
  if (name == "radau5") return std::make_unique<Radau5Solver>(true, options);
  if (name == "radau5_fixed") {
    positive(options.rtol, "rtol");
    positive(options.atol, "atol");
    return std::make_unique<Radau5Solver>(false, options);
  }
  std::string list;
  for (const auto& n : solver_names()) list += (list.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown solver '" + name + "'; known solvers: " + list);
}

}  // namespace terminus
