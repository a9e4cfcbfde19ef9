// Norms and inner products of a signal's elements, summed in the order of its storage: the error
// monitor's, shared by the engine (blocks/metrics.cpp) and the code `terminus generate` writes.
// (Eigen's vectorised reductions sum in an order that depends on the storage's alignment.)
// C++17, no dependencies.
#pragma once

#include <cmath>
#include <cstddef>

namespace terminus::kernels {

inline double dot(const double* a, const double* b, std::ptrdiff_t n) {
  double s = 0;
  for (std::ptrdiff_t k = 0; k < n; ++k) s += a[k] * b[k];
  return s;
}
// |e|_F
inline double frobenius_norm(const double* e, std::ptrdiff_t n) { return std::sqrt(dot(e, e, n)); }
// max |e_k| and its first k (0 for no elements; a NaN element is passed over)
inline double largest_abs(const double* e, std::ptrdiff_t n, std::ptrdiff_t* at = nullptr) {
  double m = 0;
  std::ptrdiff_t k_max = 0;
  for (std::ptrdiff_t k = 0; k < n; ++k)
    if (std::abs(e[k]) > m) {
      m = std::abs(e[k]);
      k_max = k;
    }
  if (at) *at = k_max;
  return m;
}

}  // namespace terminus::kernels
