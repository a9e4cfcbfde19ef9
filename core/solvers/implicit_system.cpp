#include "core/solvers/implicit_system.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace terminus {

ImplicitSystem::Cost ImplicitSystem::difference_jacobian(double t, const Vector& y, const Vector& f, Matrix& j) {
  const Index size = y.size();
  j.resize(size, size);
  column_.resize(size);
  for (Index c = 0; c < size; ++c) {
    const double delta = std::sqrt(std::numeric_limits<double>::epsilon() * std::max(1e-5, std::abs(y[c])));
    shifted_ = y;
    shifted_[c] += delta;
    residual(t, shifted_, column_);
    j.col(c) = (column_ - f) / delta;
  }
  return {size, 1};
}

ImplicitSystem::Cost OdeAsImplicitSystem::start(double t, const Vector& x, Vector& y, Vector& f, Jacobian& j) {
  n_ = x.size();
  j.sparse = false;
  exact_ = true;
  consistent_point(t, x, y, f);
  Cost cost{1, 0};
  return cost += jacobian(t, y, f, j);
}

void OdeAsImplicitSystem::consistent_point(double t, const Vector& x, Vector& y, Vector& f) {
  y = x;
  f.resize(x.size());
  ode_.derivatives(t, y, f);  // at the solver's own vector, which outlives the caller's x
}

ImplicitSystem::Cost OdeAsImplicitSystem::jacobian(double t, const Vector& y, const Vector& f, Jacobian& j) {
  if (exact_ && ode_.jacobian(y, j.dense)) return {0, 1};
  exact_ = false;
  return difference_jacobian(t, y, f, j.dense);
}

void ImplicitSolver::start(OdeSystem& system, double t0, const Vector& x0, double t_end) {
  adapter_ = std::make_unique<OdeAsImplicitSystem>(system);
  start(*adapter_, t0, x0, t_end);
}

}  // namespace terminus
