// Explicit Runge–Kutta solvers: fixed-step (ode1..ode5) and embedded adaptive (ode23, ode45).
#pragma once

#include "core/solvers/butcher_tableau.hpp"
#include "core/solvers/solver.hpp"

namespace terminus {

class RungeKuttaSolver : public Solver {
 public:
  RungeKuttaSolver(std::string name, const ButcherTableau& tableau, bool adaptive, const SolverOptions& options);

  std::string name() const override { return name_; }
  bool adaptive() const override { return adaptive_; }
  int order() const override { return tableau_.order; }
  void start(OdeSystem& system, double t0, const Vector& x0, double t_end) override;
  void step() override;
  void interpolate(double t, Vector& x) const override;

 private:
  void fixed_step();
  void adaptive_step();
  double initial_step();
  // x_new = x + h * sum_j weights[j] k_j over the first `stages` stages
  void combine(double h, const std::vector<double>& weights, int stages, Vector& out) const;
  double error_norm(double h);

  std::string name_;
  const ButcherTableau& tableau_;
  bool adaptive_;
  int real_stages_;  // stages evaluated per step; FSAL's last stage is the next step's first
  std::vector<Vector> k_;
  std::vector<Vector> k_accepted_;  // stages of the last accepted step, for dense output
  Vector x_stage_, x_new_, error_;
  long step_index_ = 0;
  double h_ = 0;
  bool rejected_last_ = false;
};

}  // namespace terminus
