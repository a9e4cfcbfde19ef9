#include "core/zero_crossing_detector.hpp"
#include "core/operating_point.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace terminus {

ZeroCrossingDetector::ZeroCrossingDetector(CompiledDiagram& diagram) : diagram_(diagram) {
  directions_.resize(static_cast<size_t>(diagram.zero_crossing_count()));
  for (size_t i = 0; i < directions_.size(); ++i) directions_[i] = static_cast<signed char>(diagram.zero_crossing_direction(static_cast<Index>(i)));
  reset();
}

void ZeroCrossingDetector::reset() {
  crossed_to_.assign(directions_.size(), 0);
  chattering_ = 0;
  last_crossing_ = -std::numeric_limits<double>::infinity();
}

void ZeroCrossingDetector::remember() { diagram_.zero_crossings(g_previous_); }

bool ZeroCrossingDetector::any_crossed(const Vector& from, const Vector& to) const {
  for (Index i = 0; i < from.size(); ++i)
    if (crossed(from[i], to[i], directions_[static_cast<size_t>(i)])) return true;
  return false;
}

long ZeroCrossingDetector::crossed_since_remembered() {
  diagram_.zero_crossings(g_now_);
  long n = 0;
  for (Index i = 0; i < g_now_.size(); ++i) n += crossed(g_previous_[i], g_now_[i], directions_[static_cast<size_t>(i)]);
  return n;
}

std::optional<LocatedCrossing> ZeroCrossingDetector::locate(double t0, double t1, const std::function<void(double, Vector&)>& g_at) {
  diagram_.zero_crossings(g_now_);
  const Index n = g_now_.size();
  const double tolerance = 100 * std::numeric_limits<double>::epsilon() * (std::abs(t1) + (t1 - t0));
  // A function that crossed where this step starts is, whatever its rounded value there, on the
  // side it crossed to; where it went from there, the sign just after the start tells: a
  // crossing back at once (a chattering switch) lies between, another later after.
  // The bracket's ends: [t0, t1] with g from the last major step and now, unless a probe moves one.
  const Vector* g0 = &g_previous_;
  const Vector* g1 = &g_now_;
  double t_end = t1;
  bool any = false;
  if (std::any_of(crossed_to_.begin(), crossed_to_.end(), [](signed char side) { return side != 0; })) {
    g_start_ = g_previous_;
    for (Index i = 0; i < n; ++i)
      if (crossed_to_[static_cast<size_t>(i)]) g_start_[i] = crossed_to_[static_cast<size_t>(i)] * std::numeric_limits<double>::min();
    g0 = &g_start_;
    const double tp = t0 + std::max(1e-3 * (t1 - t0), 1e3 * tolerance);
    if (tp < t1) {
      g_at(tp, g_probe_);
      if (any_crossed(g_start_, g_probe_)) {
        any = true;
        t_end = tp;
        g1 = &g_probe_;
      } else if (any_crossed(g_probe_, g_now_)) {
        any = true;
        t0 = tp;
        g0 = &g_probe_;
      }
    } else {
      any = any_crossed(g_start_, g_now_);
    }
  } else {
    any = any_crossed(g_previous_, g_now_);
  }
  std::fill(crossed_to_.begin(), crossed_to_.end(), 0);
  if (!any) return std::nullopt;
  LocatedCrossing c = locate_crossing(t0, *g0, t_end, *g1, directions_, tolerance, g_at);
  for (Index i = 0; i < n; ++i) {
    const auto k = static_cast<size_t>(i);
    crossed_to_[k] = crossed(c.g_left[i], c.g_right[i], directions_[k]) ? (c.g_left[i] < 0 ? 1 : -1) : 0;
  }
  diagram_.zero_crossings_located(crossed_to_);
  const double chatter = 1e3 * tolerance;
  chattering_ = c.right - last_crossing_ <= chatter ? chattering_ + 1 : 0;
  last_crossing_ = c.right;
  if (chattering_ >= 1000) {
    char text[320];
    std::snprintf(text, sizeof text,
                  "%s: 1000 zero crossings in a row within %.3g of t = %.17g: the signal chatters about 0 (a sliding mode); "
                  "set zero_crossings = off, or smooth the switch",
                  diagram_.describe_block(diagram_.zero_crossing_block(c.function)).c_str(), chatter, c.right);
    throw SimulationError(c.right, text);
  }
  return c;
}

void ZeroCrossingDetector::operating_point(StateArchive& a) {
  a.require("functions", std::to_string(directions_.size()));
  a("g_previous", g_previous_);
  a("g_now", g_now_);
  a("crossed_to", crossed_to_);
  a("last_crossing", last_crossing_);
  a("chattering", chattering_);
}

}  // namespace terminus
