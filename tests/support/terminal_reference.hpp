// The exact solution of the scalar terminal design formula de/dt = -kappa S(e), S of
// eq. (13), from the paper's own integral, eq. (16): with x = 1/(delta |e|) and
//   G(x) = sqrt(1 + x)/x - 1/2 ln((sqrt(1 + x) - 1)/(sqrt(1 + x) + 1)),
// G(x(t)) = G(x(0)) - delta kappa t, and e = 0 from t_s = G(x(0))/(delta kappa) on.
// Written independently of the engine, for the tests to compare trajectories against.
#pragma once

#include <cmath>

namespace terminus::testing {

inline double terminal_G(double x) {
  const double r = std::sqrt(1 + x);
  // ln((r - 1)/(r + 1)) = -2 atanh(1/r), accurate for large x
  return r / x + std::atanh(1 / r);
}

// e(t) for e(0) = e0.
inline double terminal_error(double e0, double kappa, double delta, double t) {
  if (e0 == 0) return 0;
  const double x0 = 1 / (delta * std::abs(e0));
  const double target = terminal_G(x0) - delta * kappa * t;
  if (target <= 0) return 0;
  // G decreases from +inf (x -> 0) to 0 (x -> inf): bisect on log x.
  double lo = std::log(x0), hi = std::log(x0);
  while (terminal_G(std::exp(hi)) > target) hi += 1;
  for (int i = 0; i < 200 && hi - lo > 1e-15 * std::max(1.0, std::abs(hi)); ++i) {
    const double mid = 0.5 * (lo + hi);
    (terminal_G(std::exp(mid)) > target ? lo : hi) = mid;
  }
  const double x = std::exp(0.5 * (lo + hi));
  return std::copysign(1 / (delta * x), e0);
}

}  // namespace terminus::testing
