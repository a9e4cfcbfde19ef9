// What located zero crossings decided for a switching block's next modes (Block::
// zero_crossing_located): kept through every major step at the crossing's time, since the
// engine may take more than one there (after a reset, after resuming the solver), and the
// block's inputs may sit a rounding short of the level they crossed.
#pragma once

#include "core/operating_point.hpp"
#include "core/value.hpp"

#include <limits>
#include <utility>
#include <vector>

namespace terminus {

template <class Mode>
class LocatedSwitches {
 public:
  void decide(Index element, Mode mode) {
    decided_.push_back({element, mode});
    fresh_ = true;
  }
  // At a major step at t: f(element, mode) for each decision, while t is the time of the first
  // major step after they were made; at any later time they are gone.
  template <class F>
  void apply(double t, F&& f) {
    if (fresh_) {
      at_ = t;
      fresh_ = false;
    }
    if (t != at_) decided_.clear();
    for (const auto& [element, mode] : decided_) f(element, mode);
  }
  void clear() {
    decided_.clear();
    fresh_ = false;
    at_ = std::numeric_limits<double>::quiet_NaN();
  }
  void operating_point(StateArchive& a) {
    std::vector<double> elements, modes;
    for (const auto& [element, mode] : decided_) {
      elements.push_back(static_cast<double>(element));
      modes.push_back(static_cast<double>(mode));
    }
    a("decided_elements", elements);
    a("decided_modes", modes);
    a("fresh", fresh_);
    a("at", at_);
    if (!a.restoring()) return;
    decided_.clear();
    for (size_t i = 0; i < elements.size() && i < modes.size(); ++i)
      decided_.push_back({static_cast<Index>(elements[i]), static_cast<Mode>(modes[i])});
  }

 private:
  std::vector<std::pair<Index, Mode>> decided_;
  bool fresh_ = false;
  double at_ = std::numeric_limits<double>::quiet_NaN();
};

}  // namespace terminus
