// The sample hits of a run's discrete rates, in order: each rate's k-th hit is k*period + offset
// (SampleTime::hit), from the first at or after the start. Hits of two rates at one instant
// (equal in floating point) are one hit of both.
#pragma once

#include "core/operating_point.hpp"
#include "core/sample_time.hpp"

#include <algorithm>
#include <limits>
#include <vector>

namespace terminus {

class SampleHits {
 public:
  SampleHits(const std::vector<SampleTime>& rates, double start) : rates_(rates), next_(rates.size()), due_(rates.size(), 0) {
    for (size_t j = 0; j < rates_.size(); ++j) next_[j] = rates_[j].first_hit_from(start);
  }
  bool empty() const { return rates_.empty(); }
  // The next hit of any rate; inf without rates.
  double next() const {
    double t = std::numeric_limits<double>::infinity();
    for (size_t j = 0; j < rates_.size(); ++j) t = std::min(t, rates_[j].hit(next_[j]));
    return t;
  }
  // At t: flags the rates that hit there (due()), moves each of them on to its next hit, and
  // says whether any did.
  bool take(double t) {
    bool any = false;
    for (size_t j = 0; j < rates_.size(); ++j) {
      due_[j] = rates_[j].hit(next_[j]) == t;
      next_[j] += due_[j];
      any = any || due_[j];
    }
    if (any) last_hit_ = t;
    return any;
  }
  // The time of the last hit taken (NaN before any).
  double last_hit() const { return last_hit_; }
  // [rate]: whether it hit at the last take().
  const std::vector<char>& due() const { return due_; }
  void operating_point(StateArchive& a) {
    a.require("rates", std::to_string(rates_.size()));
    a("next_hits", next_);
    a("due", due_);
    a("last_hit", last_hit_);
  }

 private:
  std::vector<SampleTime> rates_;
  std::vector<long> next_;  // [rate]: the index of its next hit
  std::vector<char> due_;
  double last_hit_ = std::numeric_limits<double>::quiet_NaN();
};

}  // namespace terminus
