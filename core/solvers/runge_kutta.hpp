// Explicit Runge–Kutta methods on any Butcher tableau: fixed-step, or adaptive with the
// tableau's embedded estimate. The methods themselves are data, in solvers/.
#pragma once

#include "core/solvers/butcher_tableau.hpp"
#include "core/solvers/solver.hpp"

namespace terminus {

class RungeKuttaSolver : public Solver {
 public:
  RungeKuttaSolver(const SolverInfo& info, const ButcherTableau& tableau, const SolverOptions& options);

  void start(OdeSystem& system, double t0, const Vector& x0, double t_end) override;
  void step() override;
  void interpolate(double t, Vector& x) const override;
  void resume(const Vector& x, double t_end) override;
  void operating_point(StateArchive& archive) override;

 private:
  void fixed_step();
  void adaptive_step();
  double initial_step();
  // out = x + h * sum_j weights[j] k_j over the first `stages` stages, k_0 being `first`;
  // false if `unchecked` is not finite
  bool combine(double h, const std::vector<double>& weights, int stages, const Vector& first, Vector& out,
               const Vector* unchecked = nullptr) const;
  void stages(double h, const Vector& first, Vector& out);
  double error_norm(double h);
  static constexpr Index cache_block = 256;  // elements: 2 KB a vector, within a first-level cache

  const ButcherTableau& tableau_;
  std::vector<double> error_weights_;  // b - b_embedded: the local error estimate
  int real_stages_;  // stages evaluated per step; FSAL's last stage is the next step's first
  std::vector<Vector> k_;
  std::string last_fault_;  // why the last trial was rejected for a fault, for a step-size collapse
  std::vector<Vector> k_accepted_;  // stages of the last accepted step, for dense output
  Vector x_stage_, x_new_, error_;
  double h_ = 0;
  bool rejected_last_ = false;
};

// The registry entry of an explicit Runge–Kutta method: fixed-step (the settings step and
// max_steps) or, with an embedded estimate, adaptive (rtol, atol and the step limits).
SolverInfo runge_kutta_solver(std::string name, std::string summary, const ButcherTableau& tableau, bool adaptive);

}  // namespace terminus
