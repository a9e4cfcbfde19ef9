// Sample times, as Simulink has them: continuous, discrete [period, offset], constant (never
// updated), or inherited (resolved by the compiler from the block's inputs, core/sample_times.hpp).
#pragma once

#include "core/value.hpp"

#include <string>

namespace terminus {

class SampleTime {
 public:
  enum class Kind { inherited, continuous, constant, discrete };

  SampleTime() = default;
  static SampleTime inherited() { return SampleTime(Kind::inherited); }
  static SampleTime continuous() { return SampleTime(Kind::continuous); }
  static SampleTime constant() { return SampleTime(Kind::constant); }
  // Throws std::invalid_argument unless period > 0 and 0 <= offset < period.
  static SampleTime discrete(double period, double offset = 0);
  // The `sample_time` parameter, with Simulink's codes: [period, offset] or period for a
  // discrete rate, 0 continuous, -1 inherited, inf constant. Throws std::invalid_argument.
  static SampleTime from_parameter(const Matrix& value);

  Kind kind() const { return kind_; }
  bool is_discrete() const { return kind_ == Kind::discrete; }
  double period() const { return period_; }
  double offset() const { return offset_; }
  // The k-th sample hit, k*period + offset: a product, never a running sum, so that the
  // millionth hit is as exact as the first.
  double hit(long k) const { return offset_ + static_cast<double>(k) * period_; }
  // The index of the first hit at or after t.
  long first_hit_from(double t) const;

  // "continuous", "inherited", "constant", "discrete 0.01", "discrete [0.025, 0.005]".
  std::string str() const;
  bool operator==(const SampleTime& o) const {
    return kind_ == o.kind_ && (kind_ != Kind::discrete || (period_ == o.period_ && offset_ == o.offset_));
  }
  // Discrete rates in Simulink's order: the faster first, then the smaller offset.
  bool operator<(const SampleTime& o) const {
    return period_ < o.period_ || (period_ == o.period_ && offset_ < o.offset_);
  }

 private:
  explicit SampleTime(Kind k) : kind_(k) {}
  Kind kind_ = Kind::inherited;
  double period_ = 0, offset_ = 0;
};

}  // namespace terminus
