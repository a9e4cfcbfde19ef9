// The cut of an algebraic loop: where the compiler breaks a loop of blocks that feed through,
// the signal u is read through this block's z, an algebraic unknown with the constraint
// 0 = u - z (Simulink's algebraic loop solver, Block::algebraic_constraint). Not a library
// block: only the compiler places it (core/compiler.cpp).
#pragma once

#include "core/block.hpp"

namespace terminus {

class LoopCut final : public Block {
 public:
  LoopCut() {
    u_ = declare_input("u", Feedthrough::none);
    // u's shape; in a loop that nothing else gives a shape (y = cos(y) + t), 1x1.
    z_ = declare_output("z", [this](const ShapeQuery& q) {
      if (q.stalled() && !q.known(u_)) return Shape::scalar();
      const Shape u = q[u_];
      return Shape::dense(u.rows, u.cols);
    });
  }
  AlgebraicConstraint algebraic_constraint() const override { return AlgebraicConstraint::input_minus_output; }
  void check_shapes(const ShapeQuery& q) const override {
    if (q[u_].sparse) throw ShapeError("an algebraic loop through a sparse signal cannot be solved; break it by hand", {u_});
  }
  void prepare(const Context& c) override { c.out(z_).setZero(); }  // the first guess
  void output(const Context&) override {}                            // z is the engine's
  Dependence dependence(const Context&, PortRef, PortRef) const override { return Dependence::none; }

 private:
  InputPort u_;
  OutputPort z_;
};

}  // namespace terminus
