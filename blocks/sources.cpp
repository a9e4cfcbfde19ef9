// Sources: the simulation clock and constants.
#include "core/registry.hpp"

namespace terminus {
namespace {

// clock — t, the simulation time.
class Clock final : public Block {
 public:
  explicit Clock(const Params&) { t_ = declare_output("t", shape_rules::fixed(Shape::scalar())); }
  void output(const Context& c) override { c.out(t_)(0, 0) = c.time(); }
  void output_derivative(const Context& c, int order) override { c.dout(t_, order)(0, 0) = order == 1 ? 1.0 : 0.0; }
  int derivative_order() const override { return any_order; }
  bool depends_on_time() const override { return true; }

 private:
  OutputPort t_;
};
TERMINUS_REGISTER_BLOCK(Clock, {.name = "clock",
                                .summary = "the simulation time t",
                                .formula = "y = t",
                                .derivative_rule = "dy = 1, higher orders 0",
                                .outputs = {{"t", "1x1"}},
                                .family = "sources"});

// constant — a fixed matrix; computed once, and its derivatives are zero.
class Constant final : public Block {
 public:
  explicit Constant(const Params& p) : value_(p.matrix("value")) {
    y_ = declare_output("y", shape_rules::fixed(Shape::dense(value_.rows(), value_.cols())));
  }
  void output(const Context& c) override { c.out(y_) = value_; }
  void output_derivative(const Context& c, int order) override { c.dout(y_, order).setZero(); }
  int derivative_order() const override { return any_order; }

 private:
  Matrix value_;
  OutputPort y_;
};
TERMINUS_REGISTER_BLOCK(Constant, {.name = "constant",
                                   .summary = "a constant matrix (numbers, eye, zeros, ones fold into one)",
                                   .formula = "y = value",
                                   .derivative_rule = "dy = 0",
                                   .outputs = {{"y", "shape of value"}},
                                   .params = {{"value", "", "the matrix"}},
                                   .family = "sources"});

}  // namespace
}  // namespace terminus
