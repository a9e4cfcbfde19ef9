// The interface every block implements: ports, shapes, state, evaluation and derivative rules.
//
// A block declares its ports and states in its constructor (as Drake's systems do),
// with the shape of each output given by a rule over the input shapes and, per input
// port, whether the input feeds through directly to the outputs. The engine owns every
// buffer; a block computes into them through a Context and never allocates per step.
#pragma once

#include "core/compile_options.hpp"
#include "core/sample_time.hpp"
#include "core/value.hpp"

#include <atomic>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace terminus {

// Whether an input's value is needed to compute the block's outputs at the same
// instant. Integrators (and any block whose outputs depend only on its state) have
// Feedthrough::none on their inputs, and so break feedback loops.
enum class Feedthrough { direct, none };

class StateArchive;
class Emitter;
struct Emission;

struct InputPort { int index = -1; };
struct OutputPort { int index = -1; };
struct StatePort { int index = -1; };

// Input shapes, as seen by a shape rule. Asking for a shape not yet inferred
// suspends the rule; the compiler retries it once more shapes are known.
class ShapeQuery {
 public:
  virtual ~ShapeQuery() = default;
  virtual Shape operator[](InputPort u) const = 0;
  // Whether u's shape is inferred yet (asking for it would not suspend the rule).
  virtual bool known(InputPort u) const = 0;
  // An output's own inferred shape (in check_shapes, where all are known).
  virtual Shape output(OutputPort y) const = 0;
  virtual int input_count() const = 0;
  // True when inference has stalled on a feedback loop: a rule that can fall back on a
  // default (an integrator's 1x1 initial value taken as its shape) should do so now.
  virtual bool stalled() const = 0;
  // The block whose output drives u, and the derivative order taken of that output.
  virtual const class Block& source(InputPort u, int* order = nullptr) const = 0;
};

using ShapeRule = std::function<Shape(const ShapeQuery&)>;

// Thrown by shape rules and Block::check_shapes; the compiler adds the blocks
// that drive the named ports, their shapes and their places in the file.
class ShapeError : public std::runtime_error {
 public:
  ShapeError(std::string message, std::vector<InputPort> ports = {})
      : std::runtime_error(std::move(message)), ports_(std::move(ports)) {}
  const std::vector<InputPort>& ports() const { return ports_; }

 private:
  std::vector<InputPort> ports_;
};

// The instant being evaluated, shared by every block's Context.
struct EvaluationPoint {
  double time = 0.0;
  const std::atomic<bool>* interrupt = nullptr;  // the run's stop request, while it is watched
  const double* state = nullptr;     // the whole diagram's continuous state
  double* state_derivative = nullptr;
  double* initial_state = nullptr;   // only while initial values, or reset values, are written
  double* state_tolerance = nullptr; // only while the states' absolute tolerances are written
};

// A block's view of its buffers during evaluation. order 0 is the value,
// order k the k-th time derivative.
class Context {
 public:
  double time() const { return point_->time; }
  // Throws RunInterrupted once the run has been asked to stop: for a block whose one
  // evaluation takes long (a large factorisation), to call now and then inside it.
  void check_interrupt() const;
  // What the compilation was asked to do (the settings a block reads, such as the
  // factorisation forced on every automatic solve); the defaults outside a compilation.
  const CompileOptions& options() const {
    static const CompileOptions defaults;
    return options_ ? *options_ : defaults;
  }

  // A dense signal's value, as a view of its storage (core/value.hpp): bind it with `auto`,
  // pass it as a ConstView or View; a `const Matrix&` would copy it.
  ConstView in(InputPort u) const { return view(input(u, 0)); }
  const SparseMatrix& in_sparse(InputPort u) const { return input(u, 0)->sparse; }
  const Shape& input_shape(InputPort u) const { return input(u, 0)->shape; }
  const Signal* input_signal(InputPort u, int order = 0) const { return input(u, order); }
  ConstView din(InputPort u, int order = 1) const { return view(input(u, order)); }
  const SparseMatrix& din_sparse(InputPort u, int order = 1) const { return input(u, order)->sparse; }
  // True when the compiler proved this derivative identically zero (a constant input).
  bool din_is_zero(InputPort u, int order = 1) const { return input_zero_[u.index * input_stride_ + order]; }

  View out(OutputPort y) const { return view(output(y, 0)); }
  SparseMatrix& out_sparse(OutputPort y) const { return output(y, 0)->sparse; }
  const Shape& output_shape(OutputPort y) const { return output(y, 0)->shape; }
  View dout(OutputPort y, int order = 1) const { return view(output(y, order)); }
  SparseMatrix& dout_sparse(OutputPort y, int order = 1) const { return output(y, order)->sparse; }
  // How many orders of an output are wired (1 + the highest derivative computed):
  // a block with a sparse output fixes the pattern of each in prepare().
  int output_orders(OutputPort y) const { return output_orders_[y.index]; }

  Eigen::Map<const Matrix> state(StatePort s) const {
    const Slot& k = states_[s.index];
    return {point_->state + k.offset, k.rows, k.cols};
  }
  Eigen::Map<Matrix> dstate(StatePort s) const {
    const Slot& k = states_[s.index];
    return {point_->state_derivative + k.offset, k.rows, k.cols};
  }
  Eigen::Map<Matrix> initial_state(StatePort s) const {
    const Slot& k = states_[s.index];
    return {point_->initial_state + k.offset, k.rows, k.cols};
  }
  // In Block::reset_states: the state to overwrite.
  Eigen::Map<Matrix> reset_state(StatePort s) const { return initial_state(s); }
  // A state's shape, and where it starts in the diagram's state vector (for generated code).
  Shape state_shape(StatePort s) const { return Shape::dense(states_[s.index].rows, states_[s.index].cols); }
  Index state_offset(StatePort s) const { return states_[s.index].offset; }
  Eigen::Map<Matrix> state_tolerance(StatePort s) const {
    const Slot& k = states_[s.index];
    return {point_->state_tolerance + k.offset, k.rows, k.cols};
  }

 private:
  friend class ContextWiring;
  struct Slot {
    Index offset = 0, rows = 0, cols = 0;
  };
  const Signal* input(InputPort u, int order) const { return inputs_[u.index * input_stride_ + order]; }
  static ConstView view(const Signal* s) { return s->value(); }
  static View view(Signal* s) { return s->value(); }
  Signal* output(OutputPort y, int order) const { return outputs_[y.index * output_stride_ + order]; }

  // Flat tables, [port * stride + order]: one indirection fewer than a table per port, on
  // every access of every block.
  const EvaluationPoint* point_ = nullptr;
  const CompileOptions* options_ = nullptr;
  std::vector<const Signal*> inputs_;
  std::vector<char> input_zero_;
  std::vector<Signal*> outputs_;
  int input_stride_ = 1, output_stride_ = 1;  // orders wired per port, at most
  std::vector<int> output_orders_;            // [port]
  std::vector<Slot> states_;
};

// Square-root coordinates of an activation that is not Lipschitz at 0 (S(e) ~ sqrt|e| there):
// e = phi(w), and S(phi(w)) is smooth in w. An implicit solver solves for w alongside the state
// (with the constraint e = phi(w)), so that its Newton matrix stays regular where e = 0.
class SquareRootCoordinates {
 public:
  virtual ~SquareRootCoordinates() = default;
  virtual double phi(double w) const = 0;      // e = phi(w)
  virtual double dphi(double w) const = 0;     // phi'(w)
  virtual double inverse(double e) const = 0;  // w with phi(w) = e: the starting value
  virtual double smooth(double w) const = 0;   // S(phi(w))
  virtual double dsmooth(double w) const = 0;  // d S(phi(w)) / dw
};

// A port as the dependence declarations name it: an input or an output, or a state (of a
// result: the state's derivative).
struct PortRef {
  enum class Kind { input, output, state } kind;
  int index;
  static PortRef input(InputPort u) { return {Kind::input, u.index}; }
  static PortRef output(OutputPort y) { return {Kind::output, y.index}; }
  static PortRef state(StatePort s) { return {Kind::state, s.index}; }
  bool operator==(const PortRef& o) const { return kind == o.kind && index == o.index; }
};

// How the elements of a result depend on the elements of an argument (Block::dependence).
enum class Dependence {
  all,          // any element on any element
  elementwise,  // element i on element i; on a 1x1 argument, every element on its one
  none,         // not at all (a reset input, a time-only parameter)
  pattern,      // as Block::dependence_pattern gives
};

// The residual an algebraic constraint's output makes vanish (Block::algebraic_constraint).
enum class AlgebraicConstraint { none, input, input_minus_output };

// A count a block keeps about its work (factorisations, saturations, ...), reported in
// the run summary.
struct BlockStatistic {
  std::string name;
  double value = 0;
};

// The statistics that the run summaries gather across blocks: a block that measures how an
// error settles (the error monitor) reports them under these names, and the JSON summary and
// the sweep's table collect them.
namespace settling_statistics {
inline constexpr const char* measured = "measured_settling_time";
inline constexpr const char* predicted = "predicted_settling_time";
inline constexpr const char* tolerance = "tolerance";
inline constexpr const char* initial_max_abs = "initial_max_abs";
// A crossing counts as settling only if the error then stayed below the tolerance for at least
// this fraction of the run: one in the run's last moments says nothing about staying there.
inline constexpr double settled_for_at_least = 0.05;
// Below the tolerance at the run's end, but only since this time: too late to call it settled.
inline constexpr const char* below_since = "below_since";
// Where the activation converges in finite time: when the largest element reaches 0 (eq. (18)).
inline constexpr const char* time_to_zero = "time_to_zero";
}  // namespace settling_statistics

// The conditioning that a block solving linear systems reports (solve): the smallest
// reciprocal condition estimate at an accepted step, and when. The run summaries warn when it
// falls below warn_below, about sqrt(eps): half the digits of the solution may be lost there.
namespace conditioning_statistics {
inline constexpr const char* smallest_rcond = "smallest_rcond";
inline constexpr const char* time = "smallest_rcond_time";
inline constexpr double warn_below = 1e-8;
// det M changed sign between two accepted steps: M passed through a singular matrix, however
// well conditioned it was at the steps themselves. The last such interval.
inline constexpr const char* singular_crossings = "singular_crossings";
inline constexpr const char* crossing_from = "singular_crossing_from";
inline constexpr const char* crossing_to = "singular_crossing_to";
}  // namespace conditioning_statistics

class Block {
 public:
  // Blocks whose derivative rule holds at every order (linear blocks, polynomials in t).
  static constexpr int any_order = std::numeric_limits<int>::max();

  virtual ~Block() = default;

  // y = g(t, x, u): write every output, every element of it (an output's storage may hold
  // anything before: the engine lends a signal storage of others', core/shared_buffers.cpp).
  virtual void output(const Context& c) = 0;
  // The k-th time derivative of every output, from the inputs' derivatives up to k
  // (up to k-1 for inputs without feedthrough), the state, and the outputs' lower orders.
  virtual void output_derivative(const Context& c, int order);
  // dx/dt = f(t, x, u), called after every output of the diagram is computed.
  virtual void state_derivative(const Context&) {}
  // After each accepted step (and at the start), with every signal at the accepted
  // point: Simulink's major time step. Only called if observes_major_steps().
  virtual void major_step(const Context&) {}
  virtual bool observes_major_steps() const { return false; }
  // After major_step(): a block that ends the run (stop_when) says why; "" to go on.
  virtual std::string stop_requested() const { return ""; }
  // Called before a run starts, to clear what major_step() recorded.
  virtual void reset() {}
  // What the block keeps from step to step besides its continuous states and its outputs (a
  // discrete state, a mode, a random stream, what a monitor recorded, a factorisation's pivot
  // order), saved or restored for an operating point (core/operating_point.hpp): a run resumed
  // from it goes on as the saved one did, bitwise. A block that overrides reset() overrides this.
  virtual void operating_point(const Context& /*c*/, StateArchive& /*archive*/) {}
  // After major_step(): a block may overwrite its states (an integrator's external
  // reset) through c.reset_state(); return true if it did, and the solver restarts there.
  virtual bool reset_states(const Context&) { return false; }
  // x(0), written through c.initial_state().
  virtual void initial_state(const Context&) {}
  // Absolute tolerances of its own for its states (an integrator's atol), written through
  // c.state_tolerance(); false, writing nothing, where the run's atol applies.
  virtual bool absolute_tolerance(const Context&) { return false; }
  // Called once after shapes are known and buffers are allocated, in evaluation
  // order: size work buffers, fix sparse output patterns, do symbolic analyses.
  virtual void prepare(const Context&) {}
  // Validate input shapes once all are known; throw ShapeError naming the ports.
  virtual void check_shapes(const ShapeQuery&) const {}
  // Called once after check_shapes, for a block that reads a property of the block driving
  // an input (q.source(u)): the error monitor reads the activation's S, to predict its settling time.
  // Throw ShapeError naming the port when that source will not do.
  virtual void bind_sources(const ShapeQuery&) {}

  // The highest order output_derivative() handles; 0 means the block has no rule.
  virtual int derivative_order() const { return 0; }
  // True for blocks whose outputs depend on t explicitly (the clock, noise, steps).
  virtual bool depends_on_time() const { return false; }
  // ---- implicit solvers: Jacobians along directions of the state ----------------------
  // A stateless block needs nothing here: its first-order rule output_derivative(c, 1), fed
  // the inputs' tangents in place of their time derivatives, is its tangent rule.
  // A stateful block says whether it has tangent rules. In `tangent`, state() is the direction,
  // in() an input's tangent, out() and dstate() receive the tangents; `value` is the block's
  // ordinary context at the point. A block linear in (x, u) calls output() and
  // state_derivative() on `tangent`.
  virtual bool has_tangent_rule() const { return false; }
  // True for a block whose outputs' time derivatives are 0 whatever its inputs' are (X held for
  // der(), core/held_derivative.hpp): its derivative nodes read no derivative of its inputs, and
  // its derivative rule is not its tangent rule (its tangent is its input's).
  virtual bool holds_derivatives() const { return false; }
  virtual void output_tangent(const Context& /*value*/, const Context& /*tangent*/) {}
  virtual void state_derivative_tangent(const Context& /*value*/, const Context& /*tangent*/) {}
  // Which elements of a result (an output, or a state's derivative) may depend on which of
  // an argument (an input, or a state): the sparsity of the Jacobians the implicit solvers
  // colour and assemble. Dependence::all is always safe, and the default.
  virtual Dependence dependence(const Context& /*c*/, PortRef /*of*/, PortRef /*on*/) const { return Dependence::all; }
  // For Dependence::pattern: `rows` gets, per element of `of` (column-major), the elements
  // of `on` it may depend on. Called once, after prepare().
  virtual void dependence_pattern(const Context& /*c*/, PortRef /*of*/, PortRef /*on*/, std::vector<std::vector<Index>>& /*rows*/) const {}
  // A block whose output y solves a linear system M y = r (solve) names its M and r inputs.
  // Where M does not depend on the state, an implicit solver takes y as unknowns of its own,
  // with the index-1 constraint r - M y = 0: J then keeps M's sparsity, where eliminating y
  // would make it M^-1 times that, which is dense.
  struct LinearSystemInputs {
    InputPort matrix, rhs;
  };
  virtual bool linear_system(LinearSystemInputs& /*inputs*/) const { return false; }
  // A block whose output z is an algebraic unknown: whatever makes its one input u vanish,
  // 0 = u(t, x, z) (Simulink's Algebraic Constraint), or equal z, 0 = u - z (the cut of an
  // algebraic loop, core/loop_cut.hpp). Its input has no feedthrough, so u may read z; the
  // engine solves for z at every evaluation (core/algebraic_solve.hpp), an implicit solver
  // takes z as index-1 unknowns. Its output() leaves z as the engine set it; its prepare()
  // writes the initial guess there.
  virtual AlgebraicConstraint algebraic_constraint() const { return AlgebraicConstraint::none; }
  bool is_algebraic_constraint() const { return algebraic_constraint() != AlgebraicConstraint::none; }
  // An activation that is not Lipschitz at 0 returns its square-root coordinates (its one
  // input and one output have the same size); nullptr for every other block.
  virtual const SquareRootCoordinates* square_root_coordinates() const { return nullptr; }

  // ---- shared buffers (core/shared_buffers.cpp) --------------------------------------
  // A block that integrates one input and does nothing else, y = x and dx/dt = u at every point
  // (an integrator without limits), names its ports, its only output and its only state. The
  // engine then lends y's signal the state itself and calls output() no more, and where the
  // block is the only reader of u's signal, lends that signal dx/dt and calls state_derivative()
  // no more. Both still do the work wherever the engine shares nothing (a block tested alone).
  struct Integration {
    InputPort rate;
    StatePort state;
    OutputPort output;
  };
  virtual bool integrates(Integration& /*ports*/) const { return false; }

  // ---- sample times (core/sample_time.hpp, core/sample_times.hpp) ---------------------
  // A block whose state changes only at its sample hits (a unit delay, a discrete integrator)
  // says so: the compiler then requires it to have a discrete rate, given or inherited, and
  // calls update() at each of its hits. A block of a discrete rate, whether it updates or not,
  // has its outputs computed only at its hits and held between them; their time derivatives
  // are 0 there.
  virtual bool requires_discrete_rate() const { return false; }
  // At each sample hit of the block's rate, after every output of the diagram was computed
  // there: x[k+1] = f(x[k], u[k]) (Simulink's update). Only for requires_discrete_rate().
  virtual void update(const Context&) {}
  // The `sample_time` parameter as given (inherited when none was), and the rate the compiler
  // resolved for the block.
  const SampleTime& declared_sample_time() const { return declared_sample_time_; }
  void declare_sample_time(SampleTime s) { declared_sample_time_ = s; }
  const SampleTime& sample_time() const { return sample_time_; }
  void resolve_sample_time(SampleTime s) { sample_time_ = s; }  // by the compiler

  // ---- zero crossings (Simulink's zero-crossing detection) ---------------------------
  // A block that switches where a function g of its inputs changes sign (sign, a relay, a
  // comparison, an integrator's reset) declares those functions. The adaptive solvers locate
  // each change of sign on their dense output, end the step there and take a major step
  // (major_step(), which such a block observes), where the block switches. While they do, the
  // block keeps the mode it chose at the last major step (hold_modes(true)): inside a step its
  // outputs are smooth in its inputs, as the solvers' error control assumes.
  virtual Index zero_crossing_count() const { return 0; }  // known after prepare()
  virtual void zero_crossings(const Context& /*c*/, double* /*g*/) const {}
  // +1 when only a rising crossing of g (from below 0 to 0 or above) switches the block,
  // -1 only a falling one, 0 both.
  virtual int zero_crossing_direction(Index /*i*/) const { return 0; }
  virtual void hold_modes(bool /*held*/) {}
  // Before the major step at a located crossing: function i crossed there, rising (+1) or falling
  // (-1). The block switches to the side it crossed to, whatever the sign of g at the step's end
  // (which the solver's own step may leave a rounding short of 0).
  virtual void zero_crossing_located(Index /*i*/, int /*direction*/) {}

  // ---- code generation (core/codegen/emitter.hpp, `terminus generate`) ----------------
  // Writes through e the C++ of what `what` names (the outputs at one order, dx/dt, x(0)):
  // the interpreter's arithmetic in the interpreter's order, so that the generated model gives
  // the same bits. Called after prepare(). False for a block that has no generated code, which
  // `terminus generate` then names with its place.
  virtual bool emit(Emitter& /*e*/, const Emission& /*what*/) const { return false; }

  // Counts of the block's own work so far, for the run summary; empty for most blocks.
  virtual std::vector<BlockStatistic> statistics() const { return {}; }
  // What the block chose and why, a sentence each (the automatic factorisation), for the summaries.
  virtual std::vector<std::string> remarks() const { return {}; }

  int input_count() const { return static_cast<int>(inputs_.size()); }
  int output_count() const { return static_cast<int>(outputs_.size()); }
  int state_count() const { return static_cast<int>(states_.size()); }
  const std::string& input_name(int i) const { return inputs_[i].name; }
  Feedthrough feedthrough(int i) const { return inputs_[i].feedthrough; }
  const std::string& output_name(int i) const { return outputs_[i].name; }
  const ShapeRule& output_shape_rule(int i) const { return outputs_[i].rule; }
  const std::string& state_name(int i) const { return states_[i].name; }
  const ShapeRule& state_shape_rule(int i) const { return states_[i].rule; }
  int find_input(const std::string& name) const;   // -1 when absent
  int find_output(const std::string& name) const;  // -1 when absent

 protected:
  InputPort declare_input(std::string name, Feedthrough feedthrough = Feedthrough::direct);
  OutputPort declare_output(std::string name, ShapeRule rule);
  StatePort declare_state(std::string name, ShapeRule rule);

 private:
  struct InputDecl {
    std::string name;
    Feedthrough feedthrough;
  };
  struct ShapedDecl {
    std::string name;
    ShapeRule rule;
  };
  std::vector<InputDecl> inputs_;
  std::vector<ShapedDecl> outputs_;
  std::vector<ShapedDecl> states_;
  SampleTime declared_sample_time_ = SampleTime::inherited();
  SampleTime sample_time_ = SampleTime::inherited();
};

// Shape rules shared by many blocks.
namespace shape_rules {
ShapeRule fixed(Shape s);
ShapeRule same_as(InputPort u);
ShapeRule dense_like(InputPort u);  // the size of u, always dense
}  // namespace shape_rules

}  // namespace terminus
