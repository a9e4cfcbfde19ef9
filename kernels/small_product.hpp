// mtimes's kernel for small dense operands, shared by the engine (blocks/math.cpp) and the code
// `terminus generate` writes: one arithmetic, so both give the same bits. C++17, no dependencies.
#pragma once

#include <cstddef>

namespace terminus::kernels {

// y (+)= weight a b for a (m x N) and b (N x p), column-major, coefficient by coefficient, each
// dot product summed in the order k = 0, 1, ..., N - 1, from its first term (not from 0 + it,
// which is an addition more, and +0 where the product is -0). N is a template argument, so that the
// compiler unrolls the dot products: for a 2x2, Eigen's product set-up (and its dynamic-size
// loops) costs several times the arithmetic.
template <int N>
inline void small_product(const double* a, const double* b, double* y, std::ptrdiff_t m, std::ptrdiff_t p, double weight,
                          bool accumulate) {
  for (std::ptrdiff_t j = 0; j < p; ++j, b += N, y += m)
    for (std::ptrdiff_t i = 0; i < m; ++i) {
      double dot = a[i] * b[0];
      for (int k = 1; k < N; ++k) dot += a[i + k * m] * b[k];
      y[i] = accumulate ? y[i] + weight * dot : weight * dot;
    }
}

// y (+)= s x over n elements, in one pass: a scalar times a matrix.
inline void scale(double s, const double* x, double* y, std::ptrdiff_t n, bool accumulate) {
  if (accumulate)
    for (std::ptrdiff_t k = 0; k < n; ++k) y[k] += s * x[k];
  else
    for (std::ptrdiff_t k = 0; k < n; ++k) y[k] = s * x[k];
}

}  // namespace terminus::kernels
