// The activation laws S(e) and S'(e) of Zhang networks (eq. (1)), shared by the engine's
// activation blocks (blocks/activations.cpp) and the code `terminus generate` writes: one
// arithmetic, so both give the same bits. C++17, no dependencies.
#pragma once

#include <algorithm>
#include <cmath>

namespace terminus::kernels {

inline double sgn(double e) { return static_cast<double>((e > 0) - (e < 0)); }
// |e|, or epsilon where |e| is below it: slopes infinite at 0 (|e|^r, r < 1) are taken there.
inline double capped_abs(double e, double epsilon) {
  const double a = std::abs(e);
  return a >= epsilon ? a : epsilon;
}

// linear, eq. (29): S(e) = e
inline double linear_value(double e) { return e; }
inline double linear_slope(double) { return 1.0; }

// power: |e|^p sgn(e); `a` is |e| (capped for p < 1)
inline double power_value(double e, double p) { return sgn(e) * std::pow(std::abs(e), p); }
inline double power_slope(double a, double p) { return p * std::pow(a, p - 1); }

// bipolar sigmoid: scale tanh(xi e / 2), scale = (1 + exp(-xi)) / (1 - exp(-xi))
inline double bipolar_sigmoid_value(double e, double xi, double scale) { return scale * std::tanh(xi * e / 2); }
inline double bipolar_sigmoid_slope(double e, double xi, double scale) {
  const double th = std::tanh(xi * e / 2);
  return scale * xi / 2 * (1 - th * th);
}

// power-sigmoid: e^p for |e| >= 1, the bipolar sigmoid inside
inline double power_sigmoid_value(double e, double xi, double p, double scale) {
  return std::abs(e) >= 1 ? std::pow(e, p) : bipolar_sigmoid_value(e, xi, scale);
}
inline double power_sigmoid_slope(double e, double xi, double p, double scale) {
  if (std::abs(e) >= 1) return p * std::pow(e, p - 1);
  return bipolar_sigmoid_slope(e, xi, scale);
}

// hyperbolic sine: sinh(xi e)
inline double hyperbolic_sine_value(double e, double xi) { return std::sinh(xi * e); }
inline double hyperbolic_sine_slope(double e, double xi) { return xi * std::cosh(xi * e); }

// power sum: sum_{k=1..n} e^(2k-1)
inline double power_sum_value(double e, long terms) {
  double s = 0, power = e;
  for (long k = 1; k <= terms; ++k, power *= e * e) s += power;
  return s;
}
inline double power_sum_slope(double e, long terms) {
  double s = 0, power = 1;
  for (long k = 1; k <= terms; ++k, power *= e * e) s += static_cast<double>(2 * k - 1) * power;
  return s;
}

// sign-bi-power: (|e|^r + |e|^(1/r)) sgn(e) / 2; `a` is the capped |e|
inline double sign_bi_power_value(double e, double r) {
  const double a = std::abs(e);
  return 0.5 * (std::pow(a, r) + std::pow(a, 1 / r)) * sgn(e);
}
inline double sign_bi_power_slope(double a, double r) { return 0.5 * (r * std::pow(a, r - 1) + (1 / r) * std::pow(a, 1 / r - 1)); }

// weighted sign-bi-power: k1 |e|^r sgn(e) + k2 e + k3 |e|^(1/r) sgn(e); `a` is |e|, capped where k1 > 0
inline double weighted_sign_bi_power_value(double e, double r, double k1, double k2, double k3) {
  const double a = std::abs(e);
  return (k1 * std::pow(a, r) + k3 * std::pow(a, 1 / r)) * sgn(e) + k2 * e;
}
inline double weighted_sign_bi_power_slope(double a, double r, double k1, double k2, double k3) {
  return k1 * r * std::pow(a, r - 1) + k2 + k3 / r * std::pow(a, 1 / r - 1);
}

// tunable: k1 |e|^r sgn(e) + k2 e; `a` is the capped |e|
inline double tunable_value(double e, double r, double k1, double k2) { return k1 * std::pow(std::abs(e), r) * sgn(e) + k2 * e; }
inline double tunable_slope(double a, double r, double k1, double k2) { return k1 * r * std::pow(a, r - 1) + k2; }

// saturation: e clamped to [-limit, limit]
inline double saturation_value(double e, double limit) { return std::clamp(e, -limit, limit); }
inline double saturation_slope(double e, double limit) { return std::abs(e) < limit ? 1.0 : 0.0; }

// terminal, eq. (13): sqrt(|e| / (|e| + 1/delta)) sgn(e); S'(a) = (1/delta) / (2 sqrt(a) (a + 1/delta)^1.5)
// with `a` the capped |e|
inline double terminal_value(double e, double inverse_delta) {
  const double a = std::abs(e);
  return std::copysign(std::sqrt(a / (a + inverse_delta)), e);
}
inline double terminal_slope(double a, double inverse_delta) {
  const double b = a + inverse_delta;
  return inverse_delta / (2.0 * std::sqrt(a) * b * std::sqrt(b));
}

}  // namespace terminus::kernels
