// jacobian(F, X): the exact d vec(F) / d vec(X) of a signal F with respect to a signal X it
// depends on, at the values of the current evaluation: one tangent sweep per element of X
// through the blocks between X and F, each block's first-order rule fed tangents in place of
// time derivatives (as the implicit solvers' Jacobians are). From sparse_from elements of X on,
// J is sparse: its pattern from the blocks' declared dependences, its columns coloured so
// that one sweep gives every column of a colour (core/sparsity.hpp). With der(F, hold = X)
// (core/held_derivative.hpp) it is what a Zhang network is designed from: dE/dt = (dE/dX) dX/dt
// + dE/dt|X. Not a library block: the language places it and the compiler binds it to the
// compiled diagram's buffers (attach(), then prepare()).
#pragma once

#include "core/block.hpp"
#include "core/sparsity.hpp"

#include <deque>
#include <memory>
#include <string>
#include <vector>

namespace terminus {

class CompiledDiagram;

class SignalJacobian final : public Block {
 public:
  static constexpr Index sparse_from = 100;  // elements of X

  SignalJacobian();
  ~SignalJacobian() override;
  void output(const Context& c) override;
  void check_shapes(const ShapeQuery& q) const override;
  // Once the compiled diagram's buffers are wired, before any block is prepared.
  void attach(CompiledDiagram& diagram, int self) {
    diagram_ = &diagram;
    self_ = self;
  }
  // The tangent contexts of the blocks between X and F (prepared before this block), and a
  // sparse J's pattern, before the blocks that read J are prepared. Throws std::runtime_error
  // where J cannot be had (a block on the way without a tangent rule).
  void prepare(const Context& c) override;
  // A sparse J's colours: the tangent sweeps one evaluation takes.
  std::vector<BlockStatistic> statistics() const override;

 private:
  void bind();
  void build_pattern(SparseMatrix& j);
  struct Step {
    int id;
    Block* block;
    Context* tangent;
  };
  InputPort f_, x_;
  OutputPort j_;
  std::vector<Step> steps_;
  std::deque<Context> contexts_;
  std::vector<std::unique_ptr<Signal>> storage_;
  Signal* seed_ = nullptr;            // X's tangent: a unit direction
  const Signal* result_ = nullptr;    // F's tangent; nullptr where F does not depend on X
  bool identity_ = false;             // jacobian(X, X)
  CompiledDiagram* diagram_ = nullptr;
  int self_ = -1;
  ColouredPattern coloured_;  // a sparse J's pattern and its columns' colours
};

}  // namespace terminus
