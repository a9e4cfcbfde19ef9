// algebraic — Simulink's Algebraic Constraint: the output z is whatever makes the input vanish.
#include "core/registry.hpp"

namespace terminus {
namespace {

// 0 = g(t, x, z) for z: an index-1 constraint (dg/dz regular). The engine solves it at every
// evaluation (core/algebraic_solve.hpp), starting from `initial`; an implicit solver takes z
// as unknowns of its own. g may read z (no feedthrough), so the constraint closes a loop.
class Algebraic final : public Block {
 public:
  explicit Algebraic(const Params& p) : initial_(p.matrix("initial", Matrix::Zero(1, 1))) {
    g_ = declare_input("g", Feedthrough::none);
    z_ = declare_output("z", [this](const ShapeQuery& q) {
      if (initial_.size() != 1) return Shape::dense(initial_.rows(), initial_.cols());
      // A 1x1 guess takes g's shape; in a loop that g's shape depends on, z is 1x1.
      if (q.stalled()) return Shape::scalar();
      const Shape g = q[g_];
      return Shape::dense(g.rows, g.cols);
    });
  }
  void check_shapes(const ShapeQuery& q) const override {
    const Shape g = q[g_], z = q.output(z_);
    if (g.sparse) throw ShapeError("an algebraic constraint's residual must be dense", {g_});
    if (!g.same_size(z)) throw ShapeError("the residual must have the unknown's shape, " + z.str() + ", one equation per unknown", {g_});
  }
  AlgebraicConstraint algebraic_constraint() const override { return AlgebraicConstraint::input; }
  void prepare(const Context& c) override {
    if (initial_.size() == 1) c.out(z_).setConstant(initial_(0, 0)); else c.out(z_) = initial_;
  }
  void output(const Context&) override {}  // z is the engine's
  Dependence dependence(const Context&, PortRef, PortRef) const override { return Dependence::none; }

 private:
  Matrix initial_;
  InputPort g_;
  OutputPort z_;
};
TERMINUS_REGISTER_BLOCK(Algebraic, {.name = "algebraic",
                                    .summary = "algebraic constraint: the z that makes g vanish (Simulink's Algebraic Constraint)",
                                    .formula = "0 = g(t, x, z), solved for z by Newton's iteration at every evaluation (index 1: dg/dz regular)",
                                    .derivative_rule = "none: der() of z is not available",
                                    .inputs = {{"g", "the residual, of z's shape; it may depend on z (no direct feedthrough)"}},
                                    .outputs = {{"z", "shape of initial, or of g for a 1x1 initial"}},
                                    .params = {{"initial", "0", "the first guess for z: a matrix, or a scalar for every element"}},
                                    .family = "continuous"});

}  // namespace
}  // namespace terminus
