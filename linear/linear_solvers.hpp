// The factorisations behind solve(M, B): dense LU (Eigen), KLU and UMFPACK for sparse matrices,
// and CHOLMOD for sparse symmetric positive definite ones. Each analyses the pattern
// once and factors numerically on every evaluation.
#pragma once

#include "linear/dense_lu.hpp"
#include "core/block.hpp"
#include "core/error.hpp"
#include "core/value.hpp"

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace terminus {

class LinearSolver {
 public:
  virtual ~LinearSolver() = default;
  // Once, when the pattern of M is known (the compiler's prepare step).
  virtual void analyse(const Signal& m) = 0;
  // Numeric factorisation of M's current values; throws BlockFault when M is singular,
  // badly conditioned (reciprocal condition below rcond_min) or, for CHOLMOD, not positive
  // definite. A large dense factorisation calls pause now and then (Context::check_interrupt);
  // KLU's and CHOLMOD's run to their end.
  virtual void factor(const Signal& m, const std::function<void()>& pause = {}) = 0;
  // x = M \ rhs with the last factorisation; rhs and x are n x p and distinct.
  virtual void solve(ConstView rhs, View x) = 0;
  virtual std::vector<BlockStatistic> statistics() const = 0;
  // The reciprocal condition estimate of the last factorisation (1 before the first).
  double rcond() const { return rcond_; }
  // The sign of det M at the last factorisation, 0 when the factorisation does not give it.
  virtual int determinant_sign() const { return 0; }
  // What the solver chose and why, a sentence each, for the summaries (the automatic choice).
  virtual std::vector<std::string> remarks() const { return {}; }
  // What a factorisation keeps from one to the next (core/operating_point.hpp), for m's
  // pattern: KLU the values it last pivoted at, the automatic choice what it chose. Restored,
  // the next factorisations are those of the saved run, bitwise.
  virtual void operating_point(StateArchive& archive, const Signal& m);

 protected:
  double rcond_ = 1;
};

// CHOLMOD's factor() for a matrix that is not positive definite.
class NotPositiveDefinite : public BlockFault {
 public:
  using BlockFault::BlockFault;
};

std::unique_ptr<LinearSolver> make_dense_lu_solver(double rcond_min);
std::unique_ptr<LinearSolver> make_klu_solver(double rcond_min);
std::unique_ptr<LinearSolver> make_cholmod_solver(double rcond_min);
std::unique_ptr<LinearSolver> make_umfpack_solver(double rcond_min);
// The automatic choice among KLU, UMFPACK and CHOLMOD for a sparse M, made at its first
// factorisation from the matrix itself (linear/factorisation_choice.hpp).
std::unique_ptr<LinearSolver> make_automatic_solver(double rcond_min);
// By name, one of factorisation_names (core/compile_options.hpp); "auto" is LU for a dense M.
std::unique_ptr<LinearSolver> make_linear_solver(const std::string& method, bool sparse, double rcond_min);

}  // namespace terminus
