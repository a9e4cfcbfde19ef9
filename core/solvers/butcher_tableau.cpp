#include "core/solvers/butcher_tableau.hpp"

namespace terminus {

const ButcherTableau& euler_tableau() {
  static const ButcherTableau t{1, {0.0}, {{}}, {1.0}, {}, 0, false};
  return t;
}

const ButcherTableau& heun_tableau() {
  static const ButcherTableau t{2, {0.0, 1.0}, {{}, {1.0}}, {0.5, 0.5}, {}, 0, false};
  return t;
}

// Bogacki & Shampine (1989): third order with an embedded second-order solution.
const ButcherTableau& bogacki_shampine_tableau() {
  static const ButcherTableau t = [] {
    ButcherTableau bs;
    bs.order = 3;
    bs.c = {0.0, 0.5, 0.75, 1.0};
    bs.a = {{}, {0.5}, {0.0, 0.75}, {2.0 / 9, 1.0 / 3, 4.0 / 9}};
    bs.b = {2.0 / 9, 1.0 / 3, 4.0 / 9, 0.0};
    const double embedded[] = {7.0 / 24, 1.0 / 4, 1.0 / 3, 1.0 / 8};
    for (int i = 0; i < 4; ++i) bs.b_error.push_back(bs.b[i] - embedded[i]);
    bs.error_order = 2;
    bs.first_same_as_last = true;
    return bs;
  }();
  return t;
}

const ButcherTableau& classic_rk4_tableau() {
  static const ButcherTableau t{4,
                                {0.0, 0.5, 0.5, 1.0},
                                {{}, {0.5}, {0.0, 0.5}, {0.0, 0.0, 1.0}},
                                {1.0 / 6, 1.0 / 3, 1.0 / 3, 1.0 / 6},
                                {},
                                0,
                                false};
  return t;
}

// Dormand & Prince (1980): fifth order with an embedded fourth-order solution.
const ButcherTableau& dormand_prince_tableau() {
  static const ButcherTableau t = [] {
    ButcherTableau dp;
    dp.order = 5;
    dp.c = {0.0, 1.0 / 5, 3.0 / 10, 4.0 / 5, 8.0 / 9, 1.0, 1.0};
    dp.a = {{},
            {1.0 / 5},
            {3.0 / 40, 9.0 / 40},
            {44.0 / 45, -56.0 / 15, 32.0 / 9},
            {19372.0 / 6561, -25360.0 / 2187, 64448.0 / 6561, -212.0 / 729},
            {9017.0 / 3168, -355.0 / 33, 46732.0 / 5247, 49.0 / 176, -5103.0 / 18656},
            {35.0 / 384, 0.0, 500.0 / 1113, 125.0 / 192, -2187.0 / 6784, 11.0 / 84}};
    dp.b = {35.0 / 384, 0.0, 500.0 / 1113, 125.0 / 192, -2187.0 / 6784, 11.0 / 84, 0.0};
    const double embedded[] = {5179.0 / 57600, 0.0,           7571.0 / 16695, 393.0 / 640,
                               -92097.0 / 339200, 187.0 / 2100, 1.0 / 40};
    for (int i = 0; i < 7; ++i) dp.b_error.push_back(dp.b[i] - embedded[i]);
    dp.error_order = 4;
    dp.first_same_as_last = true;
    return dp;
  }();
  return t;
}

}  // namespace terminus
