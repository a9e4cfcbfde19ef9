// Between two major steps of a run: whether the diagram's zero-crossing functions
// (Block::zero_crossings) crossed, and where first. Knows the diagram, not the solver: the run
// gives it g inside the step (from the dense output) and takes the step again to the crossing.
#pragma once

#include "core/compiled_diagram.hpp"
#include "core/zero_crossing_location.hpp"

#include <functional>
#include <optional>
#include <vector>

namespace terminus {

class ZeroCrossingDetector {
 public:
  explicit ZeroCrossingDetector(CompiledDiagram& diagram);
  Index size() const { return static_cast<Index>(directions_.size()); }
  // At a run's start.
  void reset();
  // g at the major step just taken, from the signals as they are.
  void remember();
  // After a step from t0 to t1 (the signals at t1): the first crossing in it, bracketed to
  // 100 eps (|t1| + t1 - t0), and the blocks told which of their functions crossed; nothing when
  // none did. g_at(t, g) evaluates every function at t inside the step (it overwrites the
  // signals). Throws SimulationError naming the block when 1000 crossings in a row fall at one
  // instant (a switch chattering about 0).
  std::optional<LocatedCrossing> locate(double t0, double t1, const std::function<void(double, Vector&)>& g_at);
  // Without location: how many functions crossed between the remembered g and the signals now.
  long crossed_since_remembered();
  // What it remembers of the last steps (core/operating_point.hpp).
  void operating_point(StateArchive& archive);

 private:
  bool any_crossed(const Vector& from, const Vector& to) const;
  CompiledDiagram& diagram_;
  std::vector<signed char> directions_;  // [function]: +1 rising only, -1 falling only, 0 both
  Vector g_previous_, g_now_;
  Vector g_start_, g_probe_;              // after a crossing at a step's start: g there, and just after
  std::vector<signed char> crossed_to_;  // [function]: the side (+1 / -1) it crossed to where the last step ended
  double last_crossing_ = 0;
  long chattering_ = 0;                  // crossings located in a row at one instant
};

}  // namespace terminus
