// A Butcher tableau: an explicit Runge–Kutta method as data. Each method's file (solvers/)
// holds its tableau and registers it; core/solvers/runge_kutta.cpp runs any of them.
#pragma once

#include <vector>

namespace terminus {

struct ButcherTableau {
  int order = 0;                       // of the propagated solution
  std::vector<double> c;               // nodes
  std::vector<std::vector<double>> a;  // a[i][j], j < i
  std::vector<double> b;               // weights of the propagated solution
  std::vector<double> b_embedded;      // weights of the embedded solution; empty for fixed-step methods
  int error_order = 0;                 // order of the embedded solution: h ~ err^(1/(error_order+1))
  bool first_same_as_last = false;     // the last stage is f(t + h, x_new)
  // A continuous extension: x(t0 + s h) = x0 + h sum_i b_i(s) k_i, b_i(s) = sum_j dense[i][j] s^(j+1).
  // Empty: cubic Hermite interpolation between the step's ends.
  std::vector<std::vector<double>> dense;
  int stages() const { return static_cast<int>(c.size()); }
};

}  // namespace terminus
