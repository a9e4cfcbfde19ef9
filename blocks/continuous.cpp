// Continuous blocks: the integrator.
#include "core/registry.hpp"

namespace terminus {
namespace {

// integrator — x' = u, y = x, with x(0) = initial (a 1x1 initial fills the input's shape).
class Integrator final : public Block {
 public:
  explicit Integrator(const Params& p) : initial_(p.matrix("initial", Matrix::Zero(1, 1))) {
    u_ = declare_input("u", Feedthrough::none);
    auto shape = [this](const ShapeQuery& q) {
      if (initial_.size() != 1) return Shape::dense(initial_.rows(), initial_.cols());
      // A 1x1 initial value takes the input's shape; in a loop of such blocks, it is 1x1.
      if (q.stalled()) return Shape::scalar();
      Shape u = q[u_];
      return Shape::dense(u.rows, u.cols);
    };
    x_ = declare_state("x", shape);
    y_ = declare_output("y", shape);
  }
  void check_shapes(const ShapeQuery& q) const override {
    Shape u = q[u_];
    if (u.sparse) throw ShapeError("an integrator's input must be dense", {u_});
    Shape y = q.output(y_);
    if (!u.same_size(y)) throw ShapeError("the input does not match the integrator's state, which is " + y.str(), {u_});
  }
  void initial_state(const Context& c) override {
    auto x0 = c.initial_state(x_);
    if (initial_.size() == 1) x0.setConstant(initial_(0, 0)); else x0 = initial_;
  }
  void output(const Context& c) override { c.out(y_) = c.state(x_); }
  void state_derivative(const Context& c) override { c.dstate(x_) = c.in(u_); }
  // d^k y = d^(k-1) u
  void output_derivative(const Context& c, int order) override { c.dout(y_, order) = c.din(u_, order - 1); }
  int derivative_order() const override { return any_order; }

 private:
  Matrix initial_;
  InputPort u_;
  StatePort x_;
  OutputPort y_;
};
TERMINUS_REGISTER_BLOCK(Integrator, {.name = "integrator",
                                     .summary = "continuous integrator of a matrix signal",
                                     .formula = "dx/dt = u, y = x, x(0) = initial",
                                     .derivative_rule = "dy = u (the input itself); d^k y = d^(k-1) u",
                                     .inputs = {{"u", "any dense shape (no direct feedthrough)"}},
                                     .outputs = {{"y", "shape of initial, or of u for a 1x1 initial"}},
                                     .params = {{"initial", "0", "x(0): a matrix, or a scalar for every element"}},
                                     .family = "continuous"});

}  // namespace
}  // namespace terminus
