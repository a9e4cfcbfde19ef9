// How a dense LU factorisation is judged singular, shared by the engine (linear/dense_lu.hpp) and
// the code `terminus generate` writes, so that both stop at the same matrix. C++17 and Eigen.
#pragma once

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <limits>

// Inlined where called: it runs after every factorisation of a small matrix, and a call costs
// as much as its few comparisons.
#if defined(__GNUC__)
#define TERMINUS_ALWAYS_INLINE inline __attribute__((always_inline))
#else
#define TERMINUS_ALWAYS_INLINE inline
#endif

namespace terminus::kernels {

// Below this pivot ratio the reciprocal condition is estimated instead.
constexpr double estimate_condition_below = 1e-6;

// The pivot ratio min|u_ii| / max|u_ii| of an LU factorisation's U (at most 1; 1 for an empty
// one), 0 for a zero or non-finite pivot.
template <class Pivots>
TERMINUS_ALWAYS_INLINE double pivot_ratio(const Pivots& pivots) {
  double smallest = std::numeric_limits<double>::infinity(), largest = 0;
  for (Eigen::Index i = 0; i < pivots.size(); ++i) {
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
TERMINUS_ALWAYS_INLINE double reciprocal_condition(const Lu& lu) {
  const double ratio = pivot_ratio(lu.matrixLU().diagonal());
  return ratio == 0.0 || ratio >= estimate_condition_below ? ratio : lu.rcond();
}

}  // namespace terminus::kernels
