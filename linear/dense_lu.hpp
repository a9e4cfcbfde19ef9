// LU with partial pivoting of a dense square matrix, as every dense solve in the block
// library uses it: solve(M, B), B / M and inv. Orders 1 to 6 (the networks of the paper,
// a 6-joint arm's Jacobian) use Eigen's fixed-size LU, whose loops are unrolled at compile
// time; for a 2x2 the blocked kernels of the dynamic-size LU cost more than the arithmetic.
// From order 256 on the LU is linear/blocked_lu's, which an interrupt can stop.
#pragma once

#include "kernels/lu_condition.hpp"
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

// How a factorisation is judged singular: the engine's and generated code's one rule.
using kernels::estimate_condition_below;
using kernels::pivot_ratio;
using kernels::reciprocal_condition;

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

// Which LU make_dense_lu() makes for order n: Eigen's fixed-size LU (orders 1 to 6), its
// dynamic-size one (to 255), linear/blocked_lu's (from 256).
enum class DenseLuKind { fixed, dynamic, blocked };
DenseLuKind dense_lu_kind(Index n);

// For matrices of order n (n >= 0).
std::unique_ptr<DenseLu> make_dense_lu(Index n, double rcond_min);

}  // namespace terminus
