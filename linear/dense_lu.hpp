// LU with partial pivoting of a dense square matrix, as every dense solve in the block
// library uses it: solve(M, B), B / M and inv. Orders 1 to 6 (the networks of the paper,
// a 6-joint arm's Jacobian) use Eigen's fixed-size LU, whose loops are unrolled at compile
// time; for a 2x2 the blocked kernels of the dynamic-size LU cost more than the arithmetic.
// From order 256 on the LU is linear/blocked_lu's, which an interrupt can stop.
#pragma once

#include "core/value.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <string>

namespace terminus {

// "matrix is singular (rcond 2.3e-17)"
std::string singular_message(double rcond);

// Below this pivot ratio the reciprocal condition is estimated instead.
constexpr double estimate_condition_below = 1e-6;

// The pivot ratio min|u_ii| / max|u_ii| of an LU factorisation's U (at most 1; 1 for an empty
// one), 0 for a zero or non-finite pivot.
template <class Pivots>
double pivot_ratio(const Pivots& pivots) {
  double smallest = std::numeric_limits<double>::infinity(), largest = 0;
  for (Index i = 0; i < pivots.size(); ++i) {
    const double p = std::abs(pivots[i]);
    if (p == 0.0 || !std::isfinite(p)) return 0.0;
    smallest = std::min(smallest, p);
    largest = std::max(largest, p);
  }
  return pivots.size() == 0 ? 1.0 : std::min(1.0, smallest / largest);
}

// The reciprocal condition of an LU-factorised matrix: 0 for a zero pivot (Eigen's estimate
// reports 1 for an exactly singular matrix), the pivot ratio when it is at least
// estimate_condition_below (free), Eigen's rcond estimate below that (it costs more than the
// factorisation of a small matrix, so it is computed only when the ratio raises a doubt).
template <class Lu>
double reciprocal_condition(const Lu& lu) {
  const double ratio = pivot_ratio(lu.matrixLU().diagonal());
  return ratio == 0.0 || ratio >= estimate_condition_below ? ratio : lu.rcond();
}

class DenseLu {
 public:
  virtual ~DenseLu() = default;
  // Factors m (n x n); throws BlockFault with singular_message() when the reciprocal
  // condition is below rcond_min. A large factorisation calls pause now and then (an
  // interrupt check that may throw); a small one does not.
  virtual void factor(ConstView m, const std::function<void()>& pause = {}) = 0;
  // x = M \ rhs, rhs and x n x p and distinct.
  virtual void solve(ConstView rhs, View x) const = 0;
  // x = M^-1
  virtual void inverse(View x) const = 0;
  // The reciprocal condition of the last factorisation (reciprocal_condition()).
  virtual double rcond() const = 0;
  // The sign of det M (-1, 0 or 1), from the pivots and the permutation.
  virtual int determinant_sign() const = 0;
};

// For matrices of order n (n >= 0).
std::unique_ptr<DenseLu> make_dense_lu(Index n, double rcond_min);

}  // namespace terminus
