// Binomial coefficients for Leibniz's rule d^k(ab) = sum_j C(k, j) d^j a d^(k-j) b.
#pragma once

namespace terminus {

inline double binomial(int k, int j) {
  double c = 1;
  for (int i = 1; i <= j; ++i) c = c * (k - j + i) / i;
  return c;
}

}  // namespace terminus
