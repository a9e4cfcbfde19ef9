// Activation functions of Zhang neural networks, applied element by element to the
// error E: Ė = -κ S(E). Each provides S and its slope S' for der() and Jacobians.
#include "core/registry.hpp"

#include <cmath>

namespace terminus {
namespace {

// An element-wise activation given by S and S'; derived classes give the formulas.
class Activation : public Block {
 public:
  Activation() {
    e_ = declare_input("e");
    y_ = declare_output("y", shape_rules::dense_like(e_));
  }
  void check_shapes(const ShapeQuery& q) const override {
    if (q[e_].sparse) throw ShapeError("activations take dense inputs", {e_});
  }
  void output(const Context& c) override {
    const Matrix& e = c.in(e_);
    Matrix& y = c.out(y_);
    for (Index i = 0; i < e.size(); ++i) y(i) = value(e(i));
  }
  // dS(E)/dt = S'(E) .* dE
  void output_derivative(const Context& c, int) override {
    const Matrix& e = c.in(e_);
    const Matrix& de = c.din(e_, 1);
    Matrix& y = c.dout(y_, 1);
    for (Index i = 0; i < e.size(); ++i) y(i) = slope(e(i)) * de(i);
  }
  int derivative_order() const override { return 1; }

  virtual double value(double e) const = 0;
  virtual double slope(double e) const = 0;

 protected:
  InputPort e_;
  OutputPort y_;
};

// linear — S(e) = e: the asymptotic network Ė = -ρE, eq. (29).
class Linear final : public Activation {
 public:
  explicit Linear(const Params&) {}
  double value(double e) const override { return e; }
  double slope(double) const override { return 1.0; }
};
TERMINUS_REGISTER_BLOCK(Linear, {.name = "linear",
                                 .summary = "linear activation: the asymptotic network, eq. (29)",
                                 .formula = "S(e) = e",
                                 .derivative_rule = "dS = dE",
                                 .inputs = {{"e", "any dense shape"}},
                                 .outputs = {{"y", "shape of e"}},
                                 .family = "activations"});

// terminal — the finite-value terminal activation of eq. (13):
//   S(e) = sqrt(|e| / (|e| + 1/δ)) sgn(e),  0 < δ < 1,
// bounded by 1, with slope S'(e) = (1/δ) / (2 sqrt|e| (|e| + 1/δ)^(3/2)), unbounded at 0;
// the slope is evaluated at max(|e|, epsilon) so that der() stays finite.
class Terminal final : public Activation {
 public:
  explicit Terminal(const Params& p)
      : delta_(p.scalar("delta", 0.5, Range::open(0.0, 1.0))),
        epsilon_(p.scalar("epsilon", 1e-8, Range::positive())) {}
  double value(double e) const override {
    const double a = std::abs(e);
    const double s = std::sqrt(a / (a + 1.0 / delta_));
    return e < 0 ? -s : s;
  }
  double slope(double e) const override {
    const double a = std::max(std::abs(e), epsilon_);
    const double b = a + 1.0 / delta_;
    return (1.0 / delta_) / (2.0 * std::sqrt(a) * b * std::sqrt(b));
  }
  double delta() const { return delta_; }

 private:
  double delta_;
  double epsilon_;
};
TERMINUS_REGISTER_BLOCK(Terminal, {.name = "terminal",
                                   .summary = "finite-value terminal activation of the paper, eq. (13)",
                                   .formula = "S(e) = sqrt(|e| / (|e| + 1/delta)) * sgn(e)",
                                   .derivative_rule = "dS = S'(E) .* dE, S'(e) = (1/delta) / (2 sqrt|e| (|e| + 1/delta)^1.5) at |e| >= epsilon",
                                   .inputs = {{"e", "any dense shape"}},
                                   .outputs = {{"y", "shape of e"}},
                                   .params = {{"delta", "0.5", "shape, in (0, 1)"},
                                              {"epsilon", "1e-8", "S' is evaluated at max(|e|, epsilon), since S'(0) is infinite"}},
                                   .family = "activations"});

}  // namespace
}  // namespace terminus
