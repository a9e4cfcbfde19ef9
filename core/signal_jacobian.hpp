// jacobian(F, X): the exact d vec(F) / d vec(X) of a signal F with respect to a signal X it
// depends on, at the values of the current evaluation: one tangent sweep per element of X
// through the blocks between X and F, each block's first-order rule fed tangents in place of
// time derivatives (as the implicit solvers' Jacobians are). With der(F, hold = X)
// (core/held_derivative.hpp) it is what a Zhang network is designed from: dE/dt = (dE/dX) dX/dt
// + dE/dt|X. Not a library block: the language places it and the compiler binds it to the
// compiled diagram's buffers (bind()).
#pragma once

#include "core/block.hpp"

#include <deque>
#include <memory>
#include <string>
#include <vector>

namespace terminus {

class CompiledDiagram;

class SignalJacobian final : public Block {
 public:
  SignalJacobian();
  ~SignalJacobian() override;
  void output(const Context& c) override;
  void check_shapes(const ShapeQuery& q) const override;
  // After the compiled diagram's buffers are wired: the tangent contexts of the blocks between
  // X and F. "" when bound, else why it cannot be (a block on the way without a tangent rule).
  std::string bind(CompiledDiagram& diagram, int self);

 private:
  struct Step {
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
};

}  // namespace terminus
