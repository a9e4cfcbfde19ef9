// Butcher tableaux of the explicit Runge–Kutta methods behind Simulink's solver names.
#pragma once

#include <vector>

namespace terminus {

struct ButcherTableau {
  int order = 0;                       // of the propagated solution
  std::vector<double> c;               // nodes
  std::vector<std::vector<double>> a;  // a[i][j], j < i
  std::vector<double> b;               // weights of the propagated solution
  std::vector<double> b_error;         // b - b_embedded; empty for fixed-step methods
  int error_order = 0;                 // order of the embedded solution: h ~ err^(1/(error_order+1))
  bool first_same_as_last = false;     // the last stage is f(t + h, x_new)
  int stages() const { return static_cast<int>(c.size()); }
};

const ButcherTableau& euler_tableau();             // ode1
const ButcherTableau& heun_tableau();              // ode2
const ButcherTableau& bogacki_shampine_tableau();  // ode3, ode23: 3(2), FSAL
const ButcherTableau& classic_rk4_tableau();       // ode4
const ButcherTableau& dormand_prince_tableau();    // ode5, ode45: 5(4), FSAL

}  // namespace terminus
