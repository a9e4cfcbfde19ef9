// ODE solvers with Simulink's names: fixed-step ode1..ode5, adaptive ode23 and ode45.
#pragma once

#include "core/value.hpp"

#include <memory>
#include <string>
#include <vector>

namespace terminus {

// dx/dt = f(t, x). The engine's diagrams implement it; tests use closed-form ones.
class OdeSystem {
 public:
  virtual ~OdeSystem() = default;
  virtual void derivatives(double t, const Vector& x, Vector& xdot) = 0;

  // ---- what implicit solvers ask of a system -------------------------------------------
  // Called by an implicit solver's start(), before anything below.
  virtual void prepare_implicit() {}
  // Algebraic unknowns w with constraints 0 = g(t, x, w), solved for alongside x: the
  // square-root coordinates of non-Lipschitz activations. None by default.
  virtual Index algebraic_size() const { return 0; }
  // Starting values of w, after derivatives() at the point (t, x).
  virtual void algebraic_start(Vector& /*w*/) {}
  // dg_q/dw_q at y, per unknown: each constraint involves only its own unknown of w.
  virtual void algebraic_slopes(const Vector& /*y*/, Vector& /*slopes*/) {}
  // F(t, y) = (f(t, x, w), g(t, x, w)) for y = (x, w), i.e. M y' = F with M = diag(I, 0).
  virtual void residual(double t, const Vector& y, Vector& f) { derivatives(t, y, f); }
  // dF/dy at y, which is also the point of the last residual() or derivatives() (their x,
  // with y's w); false when the system has no exact Jacobian (the solver then differences F).
  virtual bool jacobian(const Vector& /*y*/, Matrix& /*j*/) { return false; }
  // Drops the unknowns (with all that share their block) whose constraint the solver found
  // to be of index above 2; returns what it dropped, for the run summary.
  virtual std::string drop_algebraic(const std::vector<Index>& /*unknowns*/) { return ""; }
  // Why jacobian() returns false, for the run summary.
  virtual std::string jacobian_unavailable() const { return "the system has no Jacobian"; }
};

struct SolverOptions {
  double step = 1e-3;         // fixed-step methods: the step
  double rtol = 1e-3;         // adaptive methods: MATLAB's defaults
  double atol = 1e-6;
  double initial_step = 0.0;  // 0: chosen from the problem (Hairer & Wanner II.4)
  double max_step = 0.0;      // 0: a tenth of the interval, as MATLAB does
  double min_step = 0.0;      // 0: 16 eps |t|; a step collapsing below it stops the run
  long max_steps = 0;         // 0: no limit
};

struct SolverStats {
  long steps = 0;
  long rejected_steps = 0;
  long derivative_evaluations = 0;
  long jacobian_evaluations = 0;   // implicit solvers: Jacobians formed (exactly, or by differences)
  long newton_iterations = 0;
  long factorisations = 0;         // of the Newton matrices
};

class Solver {
 public:
  virtual ~Solver() = default;
  virtual std::string name() const = 0;
  virtual bool adaptive() const = 0;
  virtual int order() const = 0;
  // Implicit solvers: how the Jacobian is obtained ("exact", or why it is differenced).
  virtual std::string jacobian_method() const { return ""; }

  // Sets the initial point and evaluates f there.
  virtual void start(OdeSystem& system, double t0, const Vector& x0, double t_end);
  // Advances one step, never past t_end. Afterwards the last evaluation of f was at
  // (time(), state()), so the system's signals belong to the new point.
  virtual void step() = 0;
  // Dense output: x(t) for t in [previous_time(), time()].
  virtual void interpolate(double t, Vector& x) const;

  double time() const { return t_; }
  double previous_time() const { return t_previous_; }
  double end_time() const { return t_end_; }
  bool done() const { return t_ >= t_end_; }
  const Vector& state() const { return x_; }
  const SolverStats& stats() const { return stats_; }

 protected:
  void evaluate(double t, const Vector& x, Vector& xdot);
  // Throws SimulationError when the steps taken and rejected reach options_.max_steps (> 0).
  void check_step_budget() const;

  OdeSystem* system_ = nullptr;
  SolverOptions options_;
  SolverStats stats_;
  double t_ = 0, t_previous_ = 0, t_end_ = 0, t_start_ = 0;
  Vector x_, x_previous_;
  Vector f_, f_previous_;  // f at the current and the previous point, for Hermite interpolation
};

// Names accepted by make_solver, in the order `terminus run --help` lists them.
const std::vector<std::string>& solver_names();
// Throws std::invalid_argument for an unknown name or options out of range.
std::unique_ptr<Solver> make_solver(const std::string& name, const SolverOptions& options);

}  // namespace terminus
