#include "core/solvers/solver.hpp"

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

}  // namespace terminus
