#include "core/zero_crossing_location.hpp"

#include <algorithm>
#include <cmath>

namespace terminus {

bool crossed(double g0, double g1, int direction) {
  const bool rising = g0 < 0 && g1 >= 0, falling = g0 > 0 && g1 <= 0;
  return direction > 0 ? rising : direction < 0 ? falling : rising || falling;
}

namespace {

// The first function to cross between (gl, gr), or -1.
Index first_crossing(const Vector& gl, const Vector& gr, const std::vector<signed char>& directions) {
  for (Index i = 0; i < gl.size(); ++i)
    if (crossed(gl[i], gr[i], directions[static_cast<size_t>(i)])) return i;
  return -1;
}

}  // namespace

LocatedCrossing locate_crossing(double t0, const Vector& g0, double t1, const Vector& g1, const std::vector<signed char>& directions,
                                double tolerance, const std::function<void(double, Vector&)>& g_at) {
  LocatedCrossing out;
  double tl = t0, tr = t1;
  Vector gl = g0, gr = g1, gm(g0.size());
  int kept_side = 0;  // +1: the right end stayed last time, -1 the left (Illinois halves its g)
  double wl = 1, wr = 1;
  while (tr - tl > tolerance && out.evaluations < 200) {
    // The earliest secant estimate among the functions that cross, with Illinois weights.
    double tm = tr;
    for (Index i = 0; i < gl.size(); ++i) {
      if (!crossed(gl[i], gr[i], directions[static_cast<size_t>(i)])) continue;
      const double a = wl * gl[i], b = wr * gr[i];
      const double estimate = a == b ? 0.5 * (tl + tr) : tl + (tr - tl) * a / (a - b);
      tm = std::min(tm, estimate);
    }
    // Stay inside the bracket by a share of it, and bisect after four stalls on one side.
    const double margin = std::max(0.5 * tolerance, 0.01 * (tr - tl));
    if (std::abs(kept_side) >= 4) tm = 0.5 * (tl + tr);
    tm = std::clamp(tm, tl + margin, tr - margin);
    g_at(tm, gm);
    ++out.evaluations;
    if (first_crossing(gl, gm, directions) >= 0) {
      tr = tm;
      gr = gm;
      kept_side = kept_side < 0 ? kept_side - 1 : -1;
      wr = 1;
      wl = kept_side <= -2 ? 0.5 * wl : 1;
    } else {
      tl = tm;
      gl = gm;
      kept_side = kept_side > 0 ? kept_side + 1 : 1;
      wl = 1;
      wr = kept_side >= 2 ? 0.5 * wr : 1;
    }
  }
  out.left = tl;
  out.right = tr;
  out.function = first_crossing(gl, gr, directions);
  out.g_left = gl;
  out.g_right = gr;
  return out;
}

}  // namespace terminus
