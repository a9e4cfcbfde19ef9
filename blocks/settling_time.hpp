// Settling times of the design formula de/dt = -gain * S(e) from |e(0)|, where S has a
// closed form for it. Each activation's settling law (blocks/activations.cpp) uses its own.
#pragma once

#include <optional>
#include <string>

namespace terminus {

// Eq. (18): the finite-value terminal activation, S(e) = sqrt(|e| / (|e| + 1/delta)) sgn(e):
//   t_s = 1/(delta*gain) * [sqrt(1 + mu)/mu + 1/2 ln((sqrt(1 + mu) + 1)/(sqrt(1 + mu) - 1))],
//   mu = 1/(delta*|e(0)|).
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
