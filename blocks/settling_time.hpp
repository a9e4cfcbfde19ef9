// Settling times of the design formula de/dt = -gain S(e) (eq. (1)), element by element: the
// time from |e(0)| = a down to a level b is t = integral_b^a de / (gain S(e)). descent_time()
// computes it by quadrature from S alone, so every activation has a prediction, a new one too;
// the closed forms below are kept as checks of it (tests/blocks/activations_test.cpp).
#pragma once

#include <cmath>
#include <functional>
#include <array>
#include <limits>

namespace terminus {

// When a sampled |e| last fell below a tolerance: fed each accepted step, it places the
// crossing between the two steps around it (linearly in ln |e|), and forgets it when |e|
// rises to the tolerance again. NaN while |e| is at or above it.
class SettlingClock {
 public:
  void reset() { started_ = false, since_ = std::numeric_limits<double>::quiet_NaN(); }
  // What since() would be after update(t, value, tolerance), without recording the step.
  double peek(double t, double value, double tolerance) const {
    if (!(value < tolerance)) return std::numeric_limits<double>::quiet_NaN();
    if (started_ && std::isnan(since_) && previous_value_ > tolerance && value > 0)
      return previous_time_ + std::log(previous_value_ / tolerance) / std::log(previous_value_ / value) * (t - previous_time_);
    return started_ && !std::isnan(since_) ? since_ : t;
  }
  void update(double t, double value, double tolerance) {
    since_ = peek(t, value, tolerance);
    started_ = true;
    previous_time_ = t;
    previous_value_ = value;
  }
  double since() const { return since_; }
  // For an operating point: (started, since, previous time, previous value), and back.
  std::array<double, 4> saved() const { return {started_ ? 1.0 : 0.0, since_, previous_time_, previous_value_}; }
  void restore(const std::array<double, 4>& s) {
    started_ = s[0] != 0;
    since_ = s[1];
    previous_time_ = s[2];
    previous_value_ = s[3];
  }

 private:
  bool started_ = false;
  double since_ = std::numeric_limits<double>::quiet_NaN();
  double previous_time_ = 0, previous_value_ = 0;
};


// t = integral_to^from de / (gain S(e)), 0 <= to < from, for S odd and positive on (0, from]:
// adaptive Gauss-Kronrod in s = ln e, where the integrand e / S(e) is smooth for every law of
// the library (and S ~ sqrt(e)'s singularity at 0 becomes a decaying tail). With to = 0 the
// part below from * 1e-12 is the tail of S's power law there, S ~ k e^p: finite for p < 1
// (finite-time convergence), +infinity for p >= 1 (asymptotic: e never reaches 0).
// +infinity as well where S vanishes or turns negative on the way (e stalls above `to`).
double descent_time(const std::function<double(double)>& s, double gain, double from, double to);

// ---- closed forms, where a law has one --------------------------------------------------

// Eq. (18): the finite-value terminal activation, S(e) = sqrt(|e| / (|e| + 1/delta)) sgn(e):
//   t_s = 1/(delta*gain) * [sqrt(1 + mu)/mu + 1/2 ln((sqrt(1 + mu) + 1)/(sqrt(1 + mu) - 1))],
//   mu = 1/(delta*|e(0)|): the time to e = 0.
double terminal_settling_time(double gain, double delta, double e0);

// S(e) = |e|^p sgn(e), 0 < p < 1: exactly t_s = |e(0)|^(1-p) / (gain (1 - p)).
double power_settling_time(double gain, double p, double e0);

// Tunable, S(e) = k1 |e|^r sgn(e) + k2 e, 0 < r < 1: with u = |e|^(1-r), du/dt = -gain (1-r) (k1 + k2 u),
// so exactly t_s = ln(1 + k2 |e(0)|^(1-r) / k1) / (gain k2 (1 - r)), and |e(0)|^(1-r) / (gain k1 (1-r)) for k2 = 0.
double tunable_settling_time(double gain, double r, double k1, double k2, double e0);

// Sign-bi-power, S(e) = (|e|^r + |e|^(1/r)) sgn(e) / 2, 0 < r < 1: an upper bound from
// the |e|^r term alone, t_s <= 2 |e(0)|^(1-r) / (gain (1 - r)).
double sign_bi_power_settling_bound(double gain, double r, double e0);

}  // namespace terminus
