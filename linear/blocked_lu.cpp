#include "linear/blocked_lu.hpp"

#include <algorithm>
#include <cmath>

namespace terminus {

// LU of the panel A(first:n, first:first+width), recursively (Toledo, SIAM J. Matrix Anal.
// Appl. 18 (1997)): the left half, then the right half updated by it, down to 8 columns done
// one at a time (LAPACK's getf2). Each pivot is the column's entry of largest magnitude, and
// its row is swapped across the whole matrix.
template <class Scalar>
void BlockedLu<Scalar>::factor_panel(Index first, Index width) {
  const Index n = lu_.rows();
  if (width > 8) {
    const Index left = width / 2, right = width - left, below = n - first - left;
    factor_panel(first, left);
    auto u12 = lu_.block(first, first + left, left, right);
    lu_.block(first, first, left, left).template triangularView<Eigen::UnitLower>().solveInPlace(u12);
    lu_.block(first + left, first + left, below, right).noalias() -=
        lu_.block(first + left, first, below, left) * lu_.block(first, first + left, left, right);
    factor_panel(first + left, right);
    return;
  }
  const Index end = first + width;
  for (Index j = first; j < end; ++j) {
    Index pivot = j;
    double largest = -1;
    for (Index i = j; i < n; ++i) {
      const double magnitude = Eigen::numext::abs2(lu_(i, j));  // |a|^2: the same pivot, without hypot
      if (magnitude > largest) largest = magnitude, pivot = i;
    }
    transpositions_[j] = pivot;
    if (pivot != j) lu_.row(j).swap(lu_.row(pivot));
    const Scalar diagonal = lu_(j, j);
    if (diagonal == Scalar(0)) continue;
    lu_.col(j).segment(j + 1, n - j - 1) /= diagonal;
    lu_.block(j + 1, j + 1, n - j - 1, end - j - 1).noalias() -=
        lu_.col(j).segment(j + 1, n - j - 1) * lu_.row(j).segment(j + 1, end - j - 1);
  }
}

// For each panel: factor it, then U12 = L11^-1 A12 and A22 -= L21 U12 (Golub & Van Loan
// 3.2.11), the update in column slices of about work_between_pauses operations each.
template <class Scalar>
void BlockedLu<Scalar>::compute(const Eigen::Ref<const Square>& a, const std::function<void()>& pause) {
  lu_ = a;
  const Index n = lu_.rows();
  transpositions_.assign(static_cast<size_t>(n), 0);
  for (Index first = 0; first < n; first += panel_width) {
    const Index width = std::min(panel_width, n - first), rest = n - first - width;
    factor_panel(first, width);
    if (pause) pause();
    if (rest == 0) continue;
    auto l11 = lu_.block(first, first, width, width).template triangularView<Eigen::UnitLower>();
    auto u12 = lu_.block(first, first + width, width, rest);
    l11.solveInPlace(u12);
    const double per_column = 2.0 * static_cast<double>(rest) * static_cast<double>(width);
    const Index slice = std::max<Index>(1, static_cast<Index>(work_between_pauses / per_column));
    for (Index column = 0; column < rest; column += slice) {
      const Index columns = std::min(slice, rest - column);
      lu_.block(first + width, first + width + column, rest, columns).noalias() -=
          lu_.block(first + width, first, rest, width) * lu_.block(first, first + width + column, width, columns);
      if (pause) pause();
    }
  }
}

template <class Scalar>
double BlockedLu<Scalar>::reciprocal_condition(double norm1) const {
  const Index n = size();
  if (n == 0) return 1;
  for (Index i = 0; i < n; ++i)
    if (lu_(i, i) == Scalar(0) || !std::isfinite(std::abs(lu_(i, i)))) return 0;
  if (!(norm1 > 0)) return 0;
  // Iterate x -> A^-1 x towards the column of A^-1 of largest 1-norm (Hager's method).
  Column x = Column::Constant(n, Scalar(1.0 / static_cast<double>(n))), z(n);
  double estimate = 0;
  Index previous = -1;
  for (int iteration = 0; iteration < 5; ++iteration) {
    solve_in_place(x);
    const double norm = x.template lpNorm<1>();
    if (iteration > 0 && norm <= estimate) break;
    estimate = norm;
    for (Index i = 0; i < n; ++i) z[i] = std::abs(x[i]) > 0 ? x[i] / std::abs(x[i]) : Scalar(1);
    solve_transposed_in_place(z);
    Index largest = 0;
    z.cwiseAbs().maxCoeff(&largest);
    if (largest == previous) break;
    previous = largest;
    x.setZero();
    x[largest] = 1;
  }
  // Higham's alternative vector x_i = (-1)^i (1 + i / (n - 1)) guards against the cases
  // where the iteration stops at a local maximum.
  for (Index i = 0; i < n; ++i) x[i] = Scalar((i % 2 ? -1.0 : 1.0) * (1.0 + (n > 1 ? static_cast<double>(i) / static_cast<double>(n - 1) : 0.0)));
  solve_in_place(x);
  estimate = std::max(estimate, 2 * x.template lpNorm<1>() / (3 * static_cast<double>(n)));
  return std::isfinite(estimate) && estimate > 0 ? 1 / (norm1 * estimate) : 0;
}

template class BlockedLu<double>;
template class BlockedLu<std::complex<double>>;

}  // namespace terminus
