#include "blocks/settling_time.hpp"

#include <cmath>
#include <limits>

namespace terminus {

double terminal_settling_time(double gain, double delta, double e0) {
  if (e0 == 0) return 0.0;
  const double mu = 1.0 / (delta * std::abs(e0));
  const double root = std::sqrt(1.0 + mu);
  return (root / mu + 0.5 * std::log((root + 1.0) / (root - 1.0))) / (delta * gain);
}

double power_settling_time(double gain, double p, double e0) {
  if (!(p < 1)) return std::numeric_limits<double>::infinity();
  return std::pow(std::abs(e0), 1.0 - p) / (gain * (1.0 - p));
}

double tunable_settling_time(double gain, double r, double k1, double k2, double e0) {
  const double u0 = std::pow(std::abs(e0), 1.0 - r);
  if (k2 == 0) return u0 / (gain * k1 * (1.0 - r));
  return std::log1p(k2 * u0 / k1) / (gain * k2 * (1.0 - r));
}

double sign_bi_power_settling_bound(double gain, double r, double e0) {
  return 2.0 * std::pow(std::abs(e0), 1.0 - r) / (gain * (1.0 - r));
}

}  // namespace terminus
