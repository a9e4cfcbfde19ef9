// The algebraic constraints of a compiled diagram (Block::is_algebraic_constraint) solved at
// an evaluation: Newton's iteration on 0 = g(t, x, z) for the constraints' outputs z, given
// the state x, with dg/dz exact from the blocks' tangent rules (differenced where a block has
// none), its LU kept from solve to solve while the iteration contracts fast. Each solve starts
// from the last committed solution (the first from the blocks' initial guesses).
// Simulink solves its Algebraic Constraint blocks the same way, at every minor step.
#pragma once

#include "core/value.hpp"

#include <Eigen/LU>
#include <memory>

namespace terminus {

class CompiledDiagram;
class StateArchive;
class DiagramImplicitSystem;

class AlgebraicSolve {
 public:
  // Convergence: every update within rtol of its unknown plus rtol of the largest one.
  static constexpr double rtol = 1e-10;
  static constexpr int max_iterations = 20;
  // Throws DiagramError at the first constraint for more unknowns than limits::algebraic_unknowns
  // (its dense Newton matrix; an implicit solver needs the same solve for its consistent points).
  explicit AlgebraicSolve(CompiledDiagram& diagram);
  ~AlgebraicSolve();

  // Every signal dx/dt needs, and dx/dt, at (t, x) with z solving the constraints. Committed,
  // the solution is where the next solve starts; an observer's (a log point's) is not, so
  // that what is logged changes nothing. A solve at the committed solve's very (t, x) takes
  // its z as it is. Throws SimulationError naming the block, the time and the residual where
  // dg/dz is singular or the iteration does not converge.
  void solve(double t, const double* x, double* xdot, bool commit);
  // Back to the blocks' initial guesses, before a run.
  void reset();
  // The committed solution, where the next solve starts, and the kept LU (its matrix saved,
  // refactored when restored): core/operating_point.hpp.
  void operating_point(StateArchive& archive);

  long size() const { return size_; }
  // The committed solves' Newton iterations since reset() (an observer's are not counted).
  long iterations() const { return iterations_; }

 private:
  void iterate(double t, bool commit);
  [[noreturn]] void fail(double t, const std::string& why) const;

  CompiledDiagram& diagram_;
  std::unique_ptr<DiagramImplicitSystem> system_;
  Index n_ = 0, size_ = 0;
  Vector initial_, guess_;  // the blocks' initial guesses; the last committed solution
  Vector y_, f_, dz_;       // (x, z), (dx/dt, g), the update
  Matrix jacobian_;
  Eigen::PartialPivLU<Matrix> lu_, observer_lu_;  // the kept LU of dg/dz; an observer's own
  Matrix kept_jacobian_;                          // the dg/dz that lu_ factors
  bool has_lu_ = false;
  bool has_last_ = false;  // the committed solve's point
  double last_t_ = 0;
  Vector last_x_;
  long iterations_ = 0;
};

}  // namespace terminus
