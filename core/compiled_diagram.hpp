// A diagram after compilation: every signal's buffer allocated, every block wired to
// its buffers, and the evaluation order fixed. Evaluating it is the ODE right-hand side.
#pragma once

#include "core/diagram.hpp"

#include <memory>
#include <string>
#include <vector>

namespace terminus {

class CompiledDiagram {
 public:
  // One evaluation: the outputs of `block` at derivative `order` (0: values).
  struct Node {
    int block = -1;
    int order = 0;
  };

  CompiledDiagram(const CompiledDiagram&) = delete;
  CompiledDiagram& operator=(const CompiledDiagram&) = delete;

  Index state_size() const { return state_size_; }
  void initial_state(Vector& x0);
  // Computes every signal at (t, x) and writes dx/dt. Allocates nothing.
  // Throws SimulationError naming the block and the time when a block faults.
  void evaluate(double t, const double* x, double* xdot);
  // Tells the blocks that observe major steps that the last evaluation was an accepted point.
  void major_step();
  // Clears what blocks recorded in earlier runs.
  void reset();
  // Lets observing blocks overwrite their states in x (external resets); true if any did.
  bool apply_state_resets(Vector& x);

  const Diagram& diagram() const { return diagram_; }
  const Signal& signal(SignalRef s) const;
  Shape shape(SignalRef s) const { return signal(s).shape; }
  // Nodes computed on every evaluation, in order; and those computed once (constants).
  const std::vector<Node>& evaluation_order() const { return order_; }
  const std::vector<Node>& constant_nodes() const { return constants_; }
  bool is_constant(int block) const { return constant_block_[block]; }
  // Offset of a block's first state in the state vector, and the states' names.
  Index state_offset(int block) const { return state_offset_[block]; }

  // "integrator 'X' (file:line)": how runtime errors name a block.
  std::string describe_block(int block) const;
  // The first signal, in evaluation order, holding NaN or Inf: "E = ... holds NaN"; "" if none.
  std::string find_non_finite() const;

 private:
  friend class Compiler;
  CompiledDiagram() = default;

  struct Step {
    Block* block;
    const Context* context;
    int order;
    int block_id;
  };

  Diagram diagram_;
  std::vector<std::unique_ptr<Signal>> storage_;
  std::vector<std::vector<std::vector<Signal*>>> signals_;  // [block][port][order]
  std::vector<Context> contexts_;                           // [block]
  EvaluationPoint point_;
  std::vector<Node> order_, constants_;
  std::vector<Step> steps_;
  std::vector<int> stateful_blocks_;
  std::vector<int> observers_;
  std::vector<Index> state_offset_;
  std::vector<char> constant_block_;
  Index state_size_ = 0;
};

// Checks connections, infers shapes, expands der(), sorts the blocks and rejects
// algebraic loops. Throws DiagramError with every independent problem found.
std::unique_ptr<CompiledDiagram> compile(Diagram diagram);

}  // namespace terminus
