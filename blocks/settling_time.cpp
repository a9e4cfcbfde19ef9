#include "blocks/settling_time.hpp"

#include <boost/math/quadrature/gauss_kronrod.hpp>

#include <cmath>
#include <limits>

namespace terminus {

namespace {
constexpr double infinite = std::numeric_limits<double>::infinity();
// Below from * tail_from, integral_0 de / S(e) is taken from S's power law there.
constexpr double tail_from = 1e-12;
}  // namespace

double descent_time(const std::function<double(double)>& s, double gain, double from, double to) {
  if (!(from > to)) return 0.0;
  const double floor = to > 0 ? to : from * tail_from;
  bool stalls = false;
  // d t = de / (gain S(e)) = e / (gain S(e)) d(ln e)
  auto integrand = [&](double log_e) {
    const double e = std::exp(log_e), v = s(e);
    if (!(v > 0)) stalls = true;
    return v > 0 ? e / (gain * v) : 0.0;
  };
  double t = 0;
  if (floor < from) {
    double error = 0;
    t = boost::math::quadrature::gauss_kronrod<double, 15>::integrate(integrand, std::log(floor), std::log(from), 30, 1e-13, &error);
  }
  if (stalls || !std::isfinite(t)) return infinite;
  if (to > 0) return t;
  // S(e) ~ k e^p below the floor: p from two points, integral_0^f de / (gain k e^p) = f / ((1 - p) gain S(f)).
  const double f = floor, sf = s(f), sh = s(f / 2);
  if (!(sf > 0) || !(sh > 0)) return infinite;
  const double p = std::log(sf / sh) / std::log(2.0);
  if (!(p < 1 - 1e-6)) return infinite;
  return t + f / ((1 - p) * gain * sf);
}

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
