#include "core/sample_time.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace terminus {

SampleTime SampleTime::discrete(double period, double offset) {
  if (!(period > 0) || !std::isfinite(period))
    throw std::invalid_argument("a discrete sample time needs a finite period > 0");
  if (!(offset >= 0 && offset < period))
    throw std::invalid_argument("a sample time's offset must lie in [0, period)");
  SampleTime s(Kind::discrete);
  s.period_ = period;
  s.offset_ = offset;
  return s;
}

SampleTime SampleTime::from_parameter(const Matrix& value) {
  if (value.size() == 2) return discrete(value(0), value(1));
  if (value.size() != 1)
    throw std::invalid_argument("sample_time is a period, [period, offset], 0 (continuous), -1 (inherited) or inf (constant)");
  const double p = value(0, 0);
  if (p == 0) return continuous();
  if (p == -1) return inherited();
  if (std::isinf(p) && p > 0) return constant();
  if (p < 0) throw std::invalid_argument("a negative sample time means inherited only as -1");
  return discrete(p);
}

long SampleTime::first_hit_from(double t) const {
  long k = static_cast<long>(std::ceil((t - offset_) / period_));
  if (k < 0) k = 0;
  while (k > 0 && hit(k - 1) >= t) --k;  // the division may round up past an exact hit
  while (hit(k) < t) ++k;
  return k;
}

std::string SampleTime::str() const {
  switch (kind_) {
    case Kind::inherited: return "inherited";
    case Kind::continuous: return "continuous";
    case Kind::constant: return "constant";
    case Kind::discrete: break;
  }
  char buf[64];
  if (offset_ == 0) std::snprintf(buf, sizeof buf, "discrete %.6g", period_);
  else std::snprintf(buf, sizeof buf, "discrete [%.6g, %.6g]", period_, offset_);
  return buf;
}

}  // namespace terminus
