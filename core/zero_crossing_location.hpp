// Locating a zero crossing inside a step (Simulink's zero-crossing detection; Hairer, Nørsett &
// Wanner I, II.6, "dense output and discontinuities"): the functions g are known at both ends of
// the step and, through the solver's dense output, anywhere between; the crossing is bracketed
// by the Illinois variant of regula falsi, with bisection where it stalls.
#pragma once

#include "core/value.hpp"

#include <functional>

namespace terminus {

// Whether g went from g0 to g1 across 0 in a direction that counts: +1 rising only (from below
// 0 to 0 or above), -1 falling only, 0 either. Leaving 0 is not a crossing.
bool crossed(double g0, double g1, int direction);

struct LocatedCrossing {
  double left = 0, right = 0;  // the bracket: no crossing at `left`, crossed at `right`
  Index function = -1;         // the one that crosses first
  Vector g_left, g_right;      // every g at `left` and at `right`
  int evaluations = 0;
};

// The first crossing of g in (t0, t1], given g at both ends (some function crossed between),
// bracketed to right - left <= tolerance. `g_at(t, g)` evaluates every function at t.
LocatedCrossing locate_crossing(double t0, const Vector& g0, double t1, const Vector& g1, const std::vector<signed char>& directions,
                                double tolerance, const std::function<void(double, Vector&)>& g_at);

}  // namespace terminus
