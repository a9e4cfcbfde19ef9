// LU with partial pivoting of a large dense matrix that can be stopped part way: the Newton
// matrices of the implicit solvers, whose factorisation at a few thousand unknowns takes
// seconds. Eigen's PartialPivLU does the same arithmetic (a right-looking blocked LU, Golub &
// Van Loan, Matrix Computations, 3.2.11) but cannot be interrupted; this one calls `pause`
// after every few hundred million operations, and a pause that throws ends it.
#pragma once

#include "core/value.hpp"

#include <Eigen/Core>

#include <complex>
#include <functional>
#include <vector>

namespace terminus {

template <class Scalar>
class BlockedLu {
 public:
  using Square = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  using Column = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;

  // The panel width and the work between pauses, in floating-point operations.
  static constexpr Index panel_width = 128;
  static constexpr double work_between_pauses = 2e8;

  // P A = L U of a square a. A zero pivot is kept (the solve then gives Inf or NaN, as
  // Eigen's does), so that a singular matrix is the caller's to report.
  void compute(const Eigen::Ref<const Square>& a, const std::function<void()>& pause = {});
  // B = A^-1 B, for a column or an n x p matrix B; and B = A^-T B.
  template <class Rhs>
  void solve_in_place(Eigen::MatrixBase<Rhs>& b) const {
    for (Index i = 0; i < size(); ++i) b.row(i).swap(b.row(transpositions_[static_cast<size_t>(i)]));
    lu_.template triangularView<Eigen::UnitLower>().solveInPlace(b);
    lu_.template triangularView<Eigen::Upper>().solveInPlace(b);
  }
  template <class Rhs>
  void solve_transposed_in_place(Eigen::MatrixBase<Rhs>& b) const {
    lu_.template triangularView<Eigen::Upper>().transpose().solveInPlace(b);
    lu_.template triangularView<Eigen::UnitLower>().transpose().solveInPlace(b);
    for (Index i = size() - 1; i >= 0; --i) b.row(i).swap(b.row(transpositions_[static_cast<size_t>(i)]));
  }
  Column solve(const Column& b) const {
    Column x = b;
    solve_in_place(x);
    return x;
  }
  Index size() const { return lu_.rows(); }
  // An estimate of 1 / (||A||_1 ||A^-1||_1), given ||A||_1: Higham's estimator of ||A^-1||_1
  // (Accuracy and Stability of Numerical Algorithms, 2nd ed., Algorithm 15.4, as LAPACK's
  // gecon), a few solves with A and A' instead of the inverse. 0 for a zero pivot.
  double reciprocal_condition(double norm1) const;
  // L (unit lower) and U, packed as LAPACK's getrf leaves them; row i was swapped with
  // row transpositions()[i] at step i.
  const Square& packed() const { return lu_; }
  const std::vector<Index>& transpositions() const { return transpositions_; }

 private:
  void factor_panel(Index first, Index width);
  Square lu_;
  std::vector<Index> transpositions_;
};

extern template class BlockedLu<double>;
extern template class BlockedLu<std::complex<double>>;

}  // namespace terminus
