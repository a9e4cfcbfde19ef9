// der(F, hold = X): the partial time derivative of F with the signal X held fixed, dF/dt - (dF/dX) dX/dt.
// The language places a HeldDerivative reading F and X; before compiling, expand_held_derivatives()
// copies the blocks on the paths from X to F (those that feed through), with X read through a
// HeldValue (X itself, every time derivative 0), and connects the HeldDerivative to der() of
// the copy of F. The copies are ordinary blocks, so their derivative rules give dF/dt|X
// exactly, at any order, as der() gives dF/dt: the error function's time derivative that a
// Zhang network is designed from, without dX/dt (which it is designed to give).
// Not library blocks: only the language and that pass place them.
#pragma once

#include "core/block.hpp"
#include "core/diagram.hpp"
#include "core/error.hpp"

#include <vector>

namespace terminus {

// y = u; every time derivative of y is 0: u as a constant, for der().
class HeldValue final : public Block {
 public:
  HeldValue() {
    u_ = declare_input("u");
    y_ = declare_output("y", shape_rules::same_as(u_));
  }
  void output(const Context& c) override;
  void output_derivative(const Context& c, int order) override;
  int derivative_order() const override { return any_order; }
  void check_shapes(const ShapeQuery& q) const override;
  bool holds_derivatives() const override { return true; }
  Dependence dependence(const Context&, PortRef, PortRef) const override { return Dependence::elementwise; }

 private:
  InputPort u_;
  OutputPort y_;
};

// y = the `order`-th time derivative of F with X held: after expand_held_derivatives(), its input F
// is that derivative of the copy, and y passes it (and its own derivatives) through.
class HeldDerivative final : public Block {
 public:
  explicit HeldDerivative(int order) : order_(order) {
    f_ = declare_input("F");
    x_ = declare_input("X", Feedthrough::none);  // names what is held; never read
    y_ = declare_output("y", shape_rules::same_as(f_));
  }
  int order() const { return order_; }
  void check_shapes(const ShapeQuery& q) const override;
  void output(const Context& c) override;
  void output_derivative(const Context& c, int order) override;
  int derivative_order() const override { return any_order; }
  Dependence dependence(const Context&, PortRef, PortRef on) const override {
    return on.index == 0 ? Dependence::elementwise : Dependence::none;
  }

 private:
  int order_;
  InputPort f_, x_;
  OutputPort y_;
};

// Rewires every HeldDerivative of the diagram as above. Appends a located error for each that
// cannot be: X is a derivative, or a block on the way has state or was built in C++.
void expand_held_derivatives(Diagram& diagram, std::vector<Diagnostic>& errors);

}  // namespace terminus
