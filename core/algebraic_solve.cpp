// Newton's iteration on the diagram's algebraic constraints (core/algebraic_solve.hpp).
#include "core/algebraic_solve.hpp"

#include "core/compiled_diagram.hpp"
#include "core/diagram_implicit_system.hpp"
#include "core/error.hpp"
#include "core/limits.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace terminus {

AlgebraicSolve::AlgebraicSolve(CompiledDiagram& diagram)
    : diagram_(diagram), system_(std::make_unique<DiagramImplicitSystem>(diagram, DiagramImplicitSystem::Unknowns::algebraic)) {
  n_ = system_->state_size();
  size_ = system_->coordinate_size();
  if (size_ > limits::algebraic_unknowns) {
    const DiagramBlock& first = diagram.diagram().block(diagram.algebraic_blocks().front());
    throw DiagramError(first.info.location, "the algebraic constraints have " + std::to_string(size_) +
                                                " unknowns, over the limit of " + std::to_string(limits::algebraic_unknowns) +
                                                " that their dense Newton matrix allows");
  }
  initial_.resize(size_);
  system_->read_coordinates(initial_);  // the guesses the blocks' prepare() wrote
  y_.resize(n_ + size_);
  f_.resize(n_ + size_);
  reset();
}

AlgebraicSolve::~AlgebraicSolve() = default;

void AlgebraicSolve::reset() {
  guess_ = initial_;
  has_last_ = false;
  iterations_ = 0;
}

void AlgebraicSolve::solve(double t, const double* x, double* xdot, bool commit) {
  const Index n = n_, m = size_;
  y_.head(n) = Eigen::Map<const Vector>(x, n);
  y_.tail(m) = guess_;
  const bool committed_point = has_last_ && t == last_t_ && std::equal(x, x + n, last_x_.data());
  system_->residual(t, y_, f_);
  for (int k = 0; !committed_point; ++k) {
    if (k == max_iterations) fail(t, "Newton's iteration on the constraint did not converge in " + std::to_string(k) + " iterations");
    system_->coordinate_jacobian(t, y_, f_, jacobian_);
    lu_.compute(jacobian_);
    if (!(lu_.rcond() > 1e3 * std::numeric_limits<double>::epsilon())) {
      char why[160];
      std::snprintf(why, sizeof why, "dg/dz is singular (reciprocal condition %.2g): the constraint does not determine z", lu_.rcond());
      fail(t, why);
    }
    dz_ = lu_.solve(f_.tail(m));
    y_.tail(m) -= dz_;
    ++iterations_;
    const double largest = std::max(y_.tail(m).lpNorm<Eigen::Infinity>(), guess_.lpNorm<Eigen::Infinity>());
    bool converged = dz_.allFinite();
    for (Index q = 0; converged && q < m; ++q) converged = std::abs(dz_[q]) <= rtol * (std::abs(y_[n + q]) + largest);
    system_->residual(t, y_, f_);
    if (converged) break;
  }
  Eigen::Map<Vector>(xdot, n) = f_.head(n);
  if (!commit || committed_point) return;
  guess_ = y_.tail(m);
  has_last_ = true;
  last_t_ = t;
  last_x_ = Eigen::Map<const Vector>(x, n);
}

// Names the block of the largest residual.
void AlgebraicSolve::fail(double t, const std::string& why) const {
  Index worst = 0;
  f_.tail(size_).cwiseAbs().maxCoeff(&worst);
  char residual[96];
  std::snprintf(residual, sizeof residual, "; max |g| = %.3g", std::abs(f_[n_ + worst]));
  throw SimulationError(t, diagram_.describe_block(system_->coordinate_owner(worst)) + ": " + why + residual);
}

}  // namespace terminus
