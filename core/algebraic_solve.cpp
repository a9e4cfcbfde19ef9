// Newton's iteration on the diagram's algebraic constraints (core/algebraic_solve.hpp).
#include "core/algebraic_solve.hpp"
#include "core/operating_point.hpp"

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
  has_last_ = has_lu_ = false;
  iterations_ = 0;
}

void AlgebraicSolve::operating_point(StateArchive& a) {
  a("guess", guess_);
  a("has_lu", has_lu_);
  a("kept_jacobian", kept_jacobian_);
  a("has_last", has_last_);
  a("last_t", last_t_);
  a("last_x", last_x_);
  a("iterations", iterations_);
  if (a.restoring() && has_lu_) lu_.compute(kept_jacobian_);
}

void AlgebraicSolve::solve(double t, const double* x, double* xdot, bool commit) {
  const Index n = n_, m = size_;
  y_.head(n) = Eigen::Map<const Vector>(x, n);
  y_.tail(m) = guess_;
  const bool committed_point = has_last_ && t == last_t_ && std::equal(x, x + n, last_x_.data());
  system_->residual(t, y_, f_);
  if (!committed_point) iterate(t, commit);
  Eigen::Map<Vector>(xdot, n) = f_.head(n);
  if (!commit || committed_point) return;
  guess_ = y_.tail(m);
  has_last_ = true;
  last_t_ = t;
  last_x_ = Eigen::Map<const Vector>(x, n);
}

// Newton's iteration from y_, whose residual f_ holds. The LU of dg/dz is the one made at an
// earlier iterate (of this solve or an earlier committed one) while each update is at most a tenth
// of the last (chord iterations, as RADAU5 keeps its Jacobian); else, and where
// the kept one's update is not finite, it is made afresh at the current iterate,
// kept only by a committed solve, so that an observer's solve changes no later one.
void AlgebraicSolve::iterate(double t, bool commit) {
  const Index n = n_, m = size_;
  Eigen::PartialPivLU<Matrix>* lu = has_lu_ ? &lu_ : nullptr;
  bool fresh = false;   // the LU was made at this very iterate
  double previous = 0;  // the last update's scaled size
  for (int k = 0;; ++k) {
    if (k == max_iterations) fail(t, "Newton's iteration on the constraint did not converge in " + std::to_string(k) + " iterations");
    if (!lu) {
      system_->coordinate_jacobian(t, y_, f_, jacobian_);
      lu = commit ? &lu_ : &observer_lu_;
      lu->compute(jacobian_);
      if (commit) kept_jacobian_ = jacobian_;
      if (!(lu->rcond() > 1e3 * std::numeric_limits<double>::epsilon())) {
        char why[160];
        std::snprintf(why, sizeof why, "dg/dz is singular (reciprocal condition %.2g): the constraint does not determine z", lu->rcond());
        has_lu_ = has_lu_ && !commit;
        fail(t, why);
      }
      has_lu_ = has_lu_ || commit;
      fresh = true;
      previous = 0;
    }
    dz_ = lu->solve(f_.tail(m));
    const double largest = std::max(y_.tail(m).lpNorm<Eigen::Infinity>(), guess_.lpNorm<Eigen::Infinity>());
    double size = dz_.allFinite() ? 0 : std::numeric_limits<double>::infinity();
    for (Index q = 0; q < m && std::isfinite(size); ++q)
      size = std::max(size, std::abs(dz_[q]) / (rtol * (std::abs(y_[n + q]) + largest) + std::numeric_limits<double>::min()));
    if (!fresh && (!std::isfinite(size) || (previous > 0 && size > 0.1 * previous))) {
      lu = nullptr;  // slow with an LU of an earlier iterate: a fresh one at this one
      continue;
    }
    fresh = false;
    y_.tail(m) -= dz_;
    if (commit) ++iterations_;
    system_->residual(t, y_, f_);
    if (size <= 1) return;
    previous = size;
  }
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
