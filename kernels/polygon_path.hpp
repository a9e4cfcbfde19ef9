// polygon_path's time law, shared by the engine (blocks/robotics.cpp) and the code
// `terminus generate` writes: one arithmetic, so both give the same bits. C++17, no dependencies.
#pragma once

#include <algorithm>
#include <cmath>

namespace terminus::kernels {

// d^order r(t) of the closed path through the columns of `vertices` (rows x cols, column-major),
// one side per side_time, each covered with s(tau) = L sin^2(pi tau / (2 side_time)):
// s = L (1 - cos(2 w tau))/2 with w = pi/(2 side_time), d^k s = -(L/2) (2w)^k cos(2 w tau + k pi/2).
inline void polygon_path(double t, int order, const double* vertices, long rows, long cols, double period, double side_time, double* r) {
  double phase = std::fmod(t, period);
  if (phase < 0) phase += period;
  const long side = std::min<long>(static_cast<long>(phase / side_time), cols - 1);
  const double tau = phase - static_cast<double>(side) * side_time;
  const double* from = vertices + side * rows;
  const double* to = vertices + ((side + 1) % cols) * rows;
  const double w2 = M_PI / side_time;  // 2w
  // the fraction of the side covered, s/L, and its derivatives
  const double fraction = order == 0 ? (1 - std::cos(w2 * tau)) / 2 : -0.5 * std::pow(w2, order) * std::cos(w2 * tau + order * M_PI / 2);
  for (long i = 0; i < rows; ++i) r[i] = fraction * (to[i] - from[i]);
  if (order == 0)
    for (long i = 0; i < rows; ++i) r[i] += from[i];
}

}  // namespace terminus::kernels
