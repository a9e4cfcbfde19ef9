// The element-wise functions (sin, cos, exp, ...) with their derivatives, and the chain rule
// that der() applies through them, shared by the engine (blocks/elementwise.cpp) and the code
// `terminus generate` writes: one arithmetic, so both give the same bits. C++17, no dependencies.
#pragma once

#include <cmath>

namespace terminus::kernels {

// For each function f: f_value, f_first (f'), f_second (f''), and where there is a closed form
// f_nth (f^(k), k = 1..4); f_with_first gives f and f' together where that is cheaper (GCC turns
// a sin and a cos of the same argument into one sincos call).
inline double sin_value(double u) { return std::sin(u); }
inline double sin_first(double u) { return std::cos(u); }
inline double sin_second(double u) { return -std::sin(u); }
inline double sin_nth(double u, int k) { return std::sin(u + k * M_PI / 2); }  // sin(u + k pi/2)
inline void sin_with_first(double u, double& f, double& first) {
  f = std::sin(u);
  first = std::cos(u);
}

inline double cos_value(double u) { return std::cos(u); }
inline double cos_first(double u) { return -std::sin(u); }
inline double cos_second(double u) { return -std::cos(u); }
inline double cos_nth(double u, int k) { return std::cos(u + k * M_PI / 2); }
inline void cos_with_first(double u, double& f, double& first) {
  f = std::cos(u);
  first = -std::sin(u);
}

inline double sec2(double u) { return 1.0 / (std::cos(u) * std::cos(u)); }
inline double tan_value(double u) { return std::tan(u); }
inline double tan_first(double u) { return sec2(u); }
inline double tan_second(double u) { return 2 * std::tan(u) * sec2(u); }

inline double exp_value(double u) { return std::exp(u); }
inline double exp_first(double u) { return std::exp(u); }
inline double exp_second(double u) { return std::exp(u); }
inline double exp_nth(double u, int) { return std::exp(u); }
inline void exp_with_first(double u, double& f, double& first) { f = first = std::exp(u); }

inline double log_value(double u) { return std::log(u); }
inline double log_first(double u) { return 1 / u; }
inline double log_second(double u) { return -1 / (u * u); }
inline double log_nth(double u, int k) {  // (-1)^(k-1) (k-1)! / u^k
  double factorial = 1;
  for (int i = 2; i < k; ++i) factorial *= i;
  return (k % 2 ? 1 : -1) * factorial / std::pow(u, k);
}

inline double sqrt_value(double u) { return std::sqrt(u); }
inline double sqrt_first(double u) { return 0.5 / std::sqrt(u); }
inline double sqrt_second(double u) { return -0.25 / (u * std::sqrt(u)); }
inline double sqrt_nth(double u, int k) {  // (1/2)(1/2 - 1)...(1/2 - k + 1) u^(1/2 - k)
  double c = 1;
  for (int i = 0; i < k; ++i) c *= 0.5 - i;
  return c * std::pow(u, 0.5 - k);
}

inline double tanh_value(double u) { return std::tanh(u); }
inline double tanh_first(double u) {
  const double t = std::tanh(u);
  return 1 - t * t;
}
inline double tanh_second(double u) {
  const double t = std::tanh(u);
  return -2 * t * (1 - t * t);
}

inline double sinh_value(double u) { return std::sinh(u); }
inline double sinh_first(double u) { return std::cosh(u); }
inline double sinh_second(double u) { return std::sinh(u); }
inline double sinh_nth(double u, int k) { return k % 2 ? std::cosh(u) : std::sinh(u); }

inline double cosh_value(double u) { return std::cosh(u); }
inline double cosh_first(double u) { return std::sinh(u); }
inline double cosh_second(double u) { return std::cosh(u); }
inline double cosh_nth(double u, int k) { return k % 2 ? std::sinh(u) : std::cosh(u); }

inline double atan_value(double u) { return std::atan(u); }
inline double atan_first(double u) { return 1 / (1 + u * u); }
inline double atan_second(double u) { return -2 * u / ((1 + u * u) * (1 + u * u)); }

// d^order f(u(t)) by Faa di Bruno's formula, with u_k = d^k u and f(k) = f^(k)(u), asked for only
// as the order needs:
//   d1 = f' u1;  d2 = f'' u1^2 + f' u2;  d3 = f''' u1^3 + 3 f'' u1 u2 + f' u3;
//   d4 = f'''' u1^4 + 6 f''' u1^2 u2 + f'' (3 u2^2 + 4 u1 u3) + f' u4
template <class F>
inline double faa_di_bruno(int order, const F& f, double u1, double u2, double u3, double u4) {
  switch (order) {
    case 1: return f(1) * u1;
    case 2: return f(2) * u1 * u1 + f(1) * u2;
    case 3: return f(3) * u1 * u1 * u1 + 3 * f(2) * u1 * u2 + f(1) * u3;
    default: return f(4) * u1 * u1 * u1 * u1 + 6 * f(3) * u1 * u1 * u2 + f(2) * (3 * u2 * u2 + 4 * u1 * u3) + f(1) * u4;
  }
}

}  // namespace terminus::kernels
