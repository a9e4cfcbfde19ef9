// A diagram after compilation: every signal's buffer allocated, every block wired to
// its buffers, and the evaluation order fixed. Evaluating it is the ODE right-hand side.
#pragma once

#include "core/compile_options.hpp"
#include "core/diagram.hpp"
#include "core/error.hpp"
#include "core/sample_times.hpp"

#include <atomic>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace terminus {

class AlgebraicSolve;
class StateArchive;
class BlockFault;


class CompiledDiagram {
 public:
  // One evaluation: the outputs of `block` at derivative `order` (0: values).
  struct Node {
    int block = -1;
    int order = 0;
  };

  ~CompiledDiagram();
  CompiledDiagram(const CompiledDiagram&) = delete;
  CompiledDiagram& operator=(const CompiledDiagram&) = delete;

  Index state_size() const { return state_size_; }
  void initial_state(Vector& x0);
  // Each state's absolute tolerance: the block's own where it has one, else the run's: atol
  // as given (one per state element) or, when it is empty, `fallback`. False, leaving atol
  // empty, when neither a block nor the run gives one per state.
  bool absolute_tolerances(double fallback, Vector& atol);
  // Computes every signal at (t, x) and writes dx/dt: an observer's evaluation (a log point),
  // which leaves the algebraic constraints' next starting guess as it was. Allocates nothing
  // (but for the constraints' Newton matrix).
  // Throws SimulationError naming the block and the time when a block faults.
  void evaluate(double t, const double* x, double* xdot);
  // Simulink's minor step: computes only the signals dx/dt depends on, and skips the
  // sub-graph that depends on t alone when t is the time it was last computed at
  // (RK4's two stages at t + h/2, an accepted step's end and the next step's start).
  // With algebraic constraints, their z is solved for first (core/algebraic_solve.hpp).
  void evaluate_derivatives(double t, const double* x, double* xdot);
  // After evaluate_derivatives() at an accepted point: the remaining signals (logged
  // and observed ones that dx/dt does not need) at that same point.
  void complete_outputs();
  // Tells the blocks that observe major steps that the last evaluation was an accepted point.
  void major_step();
  // Clears what blocks recorded in earlier runs.
  void reset();
  // Gives every signal lent a slice of the state or of dx/dt (core/shared_buffers.cpp) its own
  // storage back, with the value it holds: before the buffers evaluated at go (a run's end).
  void own_buffers();
  // Every signal's value and every block's state beyond the continuous state, saved or
  // restored (core/operating_point.hpp).
  void operating_point(StateArchive& archive);
  // Lets observing blocks overwrite their states in x (external resets); true if any did.
  // True when a block that observes major steps has states, which it may reset there.
  bool may_reset_states() const { return may_reset_states_; }
  bool apply_state_resets(Vector& x);
  // After major_step(): "stop_when 'hit' (file:line): why" for the first block that ends the run, or "".
  std::string stop_requested() const;

  const Diagram& diagram() const { return diagram_; }
  const Signal& signal(SignalRef s) const;
  Shape shape(SignalRef s) const { return signal(s).shape; }
  // Nodes computed on every evaluation, in order; and those computed once (constants).
  const std::vector<Node>& evaluation_order() const { return order_; }
  const std::vector<Node>& constant_nodes() const { return constants_; }
  // How many of the evaluation order's nodes dx/dt needs, and how many of those depend on t alone.
  int derivative_node_count() const { return static_cast<int>(derivative_steps_.size()); }
  int time_only_node_count() const { return time_only_steps_; }
  bool is_constant(int block) const { return constant_block_[block]; }
  // Offset of a block's first state in the state vector, and the states' names.
  Index state_offset(int block) const { return state_offset_[block]; }

  // ---- sample times ----------------------------------------------------------------
  const SampleTime& sample_time(int block) const { return rates_.of_block[block]; }
  // The distinct discrete rates, fastest first; and whether a node of that rate is a discrete one.
  const std::vector<SampleTime>& discrete_rates() const { return rates_.discrete; }
  // A sample hit at t of the rates flagged in `outputs` (one flag per discrete rate): every
  // signal is computed at (t, x), those rates' blocks included, and then the blocks of the rates
  // flagged in `updates` update their discrete states (Block::update), in evaluation order.
  // Between hits, a discrete block's outputs hold.
  void sample_hit(double t, const double* x, const std::vector<char>& outputs, const std::vector<char>& updates);

  // ---- zero crossings ---------------------------------------------------------------
  // The blocks' zero-crossing functions (Block::zero_crossings), at the last evaluation.
  Index zero_crossing_count() const { return zero_crossing_count_; }
  void zero_crossings(Vector& g) const;
  int zero_crossing_direction(Index i) const { return zero_crossing_direction_[i]; }
  // The block that crossing function i belongs to.
  int zero_crossing_block(Index i) const;
  // Tells each block which of its functions crossed at the located crossing: per function, +1
  // rising, -1 falling, 0 not.
  void zero_crossings_located(const std::vector<signed char>& crossed);
  // While modes are held, a block with zero crossings keeps the mode of the last major step.
  void hold_modes(bool held);

  // "integrator 'X' (file:line)": how runtime errors name a block.
  std::string describe_block(int block) const;
  // The first signal dx/dt needs, in evaluation order, holding NaN or Inf: "E = ... holds NaN"; "" if none.
  std::string find_non_finite(int* culprit = nullptr) const;
  // Throws SimulationError at t naming that signal, for a state derivative found non-finite.
  [[noreturn]] void non_finite_fault(double t) const;

  // ---- for systems built on this one (the implicit system) ----------------------------
  // One node of the schedule.
  struct Step {
    Block* block;
    const Context* context;
    int order;
    int block_id;
    bool time_only;  // depends on t alone: no state upstream, no block observing major steps
    int rate;        // its discrete rate's index (computed only at that rate's hits), or -1
    bool lent = false;  // an integrator's output, lent the state: nothing to compute
  };
  // The nodes dx/dt needs: the time_only_node_count() on t alone first, then the others.
  const std::vector<Step>& derivative_schedule() const { return derivative_steps_; }
  // evaluate_derivatives() in parts, so that a caller may put values of its own between
  // nodes: the point and the nodes on t alone; nodes [from, to) of the schedule; and dx/dt
  // from the stateful blocks. Each throws SimulationError naming the block that faults.
  void begin_derivatives(double t, const double* x, double* xdot);
  void run_derivative_nodes(int from, int to);
  void end_derivatives();
  Signal& buffer(SignalRef s) { return *signals_[s.block][s.port][s.order]; }
  Context& context(int block) { return contexts_[block]; }
  const EvaluationPoint* point() const { return &point_; }
  // How many evaluations have begun: a reader of the signals (the tangent Jacobian) can tell
  // whether someone else (an observer at a log point) has evaluated since it last did.
  unsigned long evaluation_count() const { return evaluations_; }
  // While flag is set (nullptr: none), every evaluation starts by reading it and, once it is
  // true, throws RunInterrupted: a run stops inside a long step, not only between steps.
  void watch_interrupt(const std::atomic<bool>* flag) { point_.interrupt = flag; }
  void check_interrupt() const {
    if (point_.interrupt && point_.interrupt->load(std::memory_order_relaxed)) throw RunInterrupted(point_.time);
  }
  const std::vector<int>& stateful_blocks() const { return stateful_blocks_; }
  // What the compiler noted of a diagram it compiled: each algebraic loop it cut.
  const std::vector<Diagnostic>& notes() const { return notes_; }
  // The blocks whose outputs are algebraic unknowns (Block::is_algebraic_constraint), how
  // many unknowns they have, and the Newton iterations that solved them since reset().
  const std::vector<int>& algebraic_blocks() const { return algebraic_blocks_; }
  long algebraic_unknowns() const;
  long algebraic_iterations() const;

 private:
  friend class Compiler;
  friend std::unique_ptr<CompiledDiagram> compile(Diagram diagram, const CompileOptions& options);
  CompiledDiagram();

  static void run(const Step& s);
  bool skipped(const Step& s) const { return s.lent || (s.rate >= 0 && !hit_[s.rate]); }
  void share_buffers();  // core/shared_buffers.cpp
  void lend_buffers(const double* x, double* xdot) {
    for (const Lent& l : lent_state_) l.signal->borrow(const_cast<double*>(x) + l.offset);  // read only: its writer, output(), is no longer called
    for (const Lent& l : lent_derivative_) l.signal->borrow(xdot + l.offset);
  }
  void list_zero_crossings();  // output() or output_derivative() of one node
  [[noreturn]] void fault(int block, const BlockFault& e);

  Diagram diagram_;
  std::vector<std::unique_ptr<Signal>> storage_;
  std::vector<std::vector<std::vector<Signal*>>> signals_;  // [block][port][order]
  std::vector<Context> contexts_;                           // [block]
  EvaluationPoint point_;
  CompileOptions options_;  // what every block's Context reads of the compilation's options
  unsigned long evaluations_ = 0;
  std::vector<Node> order_, constants_;
  std::vector<Step> steps_;             // every node, in evaluation order
  std::vector<Step> derivative_steps_;  // the nodes dx/dt needs: those on t alone, then the others
  int time_only_steps_ = 0;             // how many of them depend on t alone
  std::vector<Step> output_steps_;      // the others
  double time_only_time_ = std::numeric_limits<double>::quiet_NaN();  // t of the time-only nodes' values
  std::vector<int> stateful_blocks_;
  std::vector<int> derivative_blocks_;  // those whose state_derivative() writes dx/dt
  struct Lent {
    Signal* signal;
    Index offset;  // in the state and in dx/dt
  };
  std::vector<Lent> lent_state_, lent_derivative_;  // signals lent a slice of x, of dx/dt
  std::vector<int> algebraic_blocks_;
  std::vector<Diagnostic> notes_;
  std::unique_ptr<AlgebraicSolve> algebraic_;  // their Newton iteration, where there are any
  std::vector<int> observers_;
  bool may_reset_states_ = false;
  DiagramRates rates_;
  std::vector<char> hit_;      // [rate]: its nodes are computed in this evaluation
  std::vector<int> updaters_;  // blocks that update at their hits, in evaluation order
  Vector hit_scratch_;         // dx/dt of a hit's evaluation
  std::vector<int> zero_crossing_blocks_;       // blocks with zero crossings
  std::vector<Index> zero_crossing_offset_;     // [of those]: their first function's index
  std::vector<signed char> zero_crossing_direction_;
  Index zero_crossing_count_ = 0;
  std::vector<Index> state_offset_;
  std::vector<char> constant_block_;
  Index state_size_ = 0;
};


// Checks connections, infers shapes, expands der(), sorts the blocks and cuts (or rejects)
// algebraic loops. Throws DiagramError with every independent problem found.
std::unique_ptr<CompiledDiagram> compile(Diagram diagram, const CompileOptions& options = {});

}  // namespace terminus
