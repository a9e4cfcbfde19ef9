// Element-wise functions of a signal: sin, cos, exp, ... each with its derivatives
// (f', f'', and up to the fourth where they have a closed form), so der() passes through
// them by the chain rule (Faa di Bruno's formula) to second order, or fourth.
#include "kernels/elementwise_functions.hpp"
#include "core/codegen/emitter.hpp"
#include "core/registry.hpp"

#include <cmath>

namespace terminus {
namespace {

struct ElementwiseFunction {
  const char* name;
  const char* formula;
  double (*value)(double);
  double (*first)(double);   // f'
  double (*second)(double);  // f''
  double (*nth)(double, int) = nullptr;  // f^(k) for k = 1..4, where there is a closed form
  // f and f' together, where that is cheaper than apart (sin and cos in one sincos call)
  void (*with_first)(double u, double& f, double& first) = nullptr;
};

// Each entry's functions are the kernels named after it (kernels/elementwise_functions.hpp),
// which generated code calls by that name.
#define TERMINUS_FUNCTION(f, formula) \
  #f, formula, kernels::f##_value, kernels::f##_first, kernels::f##_second
const ElementwiseFunction functions[] = {
    {TERMINUS_FUNCTION(sin, "y = sin(u)"), kernels::sin_nth, kernels::sin_with_first},
    {TERMINUS_FUNCTION(cos, "y = cos(u)"), kernels::cos_nth, kernels::cos_with_first},
    {TERMINUS_FUNCTION(tan, "y = tan(u)")},
    {TERMINUS_FUNCTION(exp, "y = exp(u)"), kernels::exp_nth, kernels::exp_with_first},
    {TERMINUS_FUNCTION(log, "y = log(u), natural logarithm"), kernels::log_nth},
    {TERMINUS_FUNCTION(sqrt, "y = sqrt(u)"), kernels::sqrt_nth},
    {TERMINUS_FUNCTION(tanh, "y = tanh(u)")},
    {TERMINUS_FUNCTION(sinh, "y = sinh(u)"), kernels::sinh_nth},
    {TERMINUS_FUNCTION(cosh, "y = cosh(u)"), kernels::cosh_nth},
    {TERMINUS_FUNCTION(atan, "y = atan(u)")},
};
#undef TERMINUS_FUNCTION

// One block type per function; the function table gives value and derivatives.
class Elementwise final : public Block {
 public:
  Elementwise(const Params&, const ElementwiseFunction& f) : f_(f) {
    u_ = declare_input("u");
    y_ = declare_output("y", shape_rules::dense_like(u_));
  }
  void check_shapes(const ShapeQuery& q) const override {
    if (q[u_].sparse) throw ShapeError(std::string(f_.name) + " of a sparse matrix is not supported", {u_});
  }
  // Element i of the result from element i of each argument (Jacobian sparsity).
  Dependence dependence(const Context&, PortRef, PortRef) const override { return Dependence::elementwise; }
  void prepare(const Context& c) override {
    if (!f_.with_first) return;
    memo_input_.resize(c.input_shape(u_).rows, c.input_shape(u_).cols);
    memo_first_.resizeLike(memo_input_);
  }
  void output(const Context& c) override {
    const auto u = c.in(u_);
    auto y = c.out(y_);
    if (!f_.with_first) {
      for (Index i = 0; i < u.size(); ++i) y(i) = f_.value(u(i));
      return;
    }
    // f' at the same u as well, for the derivative nodes that follow: der() of sin(3t) is
    // cos(3t) 3, at the t just computed.
    for (Index i = 0; i < u.size(); ++i) f_.with_first(u(i), y(i), memo_first_(i));
    memo_input_ = u;
    memo_valid_ = true;
  }
  // Faa di Bruno, with u_k = d^k u:
  //   d1 = f' u1;  d2 = f'' u1^2 + f' u2;  d3 = f''' u1^3 + 3 f'' u1 u2 + f' u3;
  //   d4 = f'''' u1^4 + 6 f''' u1^2 u2 + f'' (3 u2^2 + 4 u1 u3) + f' u4
  void output_derivative(const Context& c, int order) override {
    const auto u = c.in(u_);
    auto y = c.dout(y_, order);
    auto d = [&](int k, Index i) { return k <= order && !c.din_is_zero(u_, k) ? c.din(u_, k)(i) : 0.0; };
    // f'(u) from output() when u is the same (compared exactly; a NaN never matches)
    const bool memo = memo_valid_ && (u.array() == memo_input_.array()).all();
    for (Index i = 0; i < u.size(); ++i) {
      const double x = u(i);
      auto f = [&](int k) { return k == 1 ? (memo ? memo_first_(i) : f_.first(x)) : k == 2 ? f_.second(x) : f_.nth(x, k); };
      y(i) = kernels::faa_di_bruno(order, f, d(1, i), d(2, i), d(3, i), d(4, i));
    }
  }
  int derivative_order() const override { return f_.nth ? 4 : 2; }
  // The same: output() keeps f' in a memo where the function gives it with f, which a
  // derivative at the same u reads.
  bool emit(Emitter& g, const Emission& what) const override {
    g.include("kernels/elementwise_functions.hpp");
    const std::string k = std::string(kernel_prefix) + f_.name, n = std::to_string(g.input_shape(u_).size()), u = g.in(u_);
    const std::string loop = "for (int i = 0; i < " + n + "; ++i) ";
    if (what.order == 0) {
      if (!f_.with_first) return g.line(loop + g.out(y_) + "[i] = " + k + "_value(" + u + "[i]);"), true;
      g.line(loop + k + "_with_first(" + u + "[i], " + g.out(y_) + "[i], " + memo_name(g, "first") + "[i]);");
      g.line("std::copy(" + u + ", " + u + " + " + n + ", " + memo_name(g, "input") + ");");
      g.line(memo_name(g, "valid") + " = true;");
      return true;
    }
    std::string u_k[4];
    for (int j = 1; j <= 4; ++j) u_k[j - 1] = j <= what.order && !g.din_is_zero(u_, j) ? g.in(u_, j) + std::string("[i]") : "0.0";
    std::string first = k + "_first(ui)";
    if (f_.with_first) {
      g.line("const bool memo = " + memo_name(g, "valid") + " && std::equal(" + u + ", " + u + " + " + n + ", " + memo_name(g, "input") + ");");
      first = "(memo ? " + memo_name(g, "first") + "[i] : " + first + ")";
    }
    const std::string nth = f_.nth ? k + "_nth(ui, k)" : "0.0";
    g.line(loop + "{\n  const double ui = " + u + "[i];\n  auto f = [&](int k) { return k == 1 ? " + first + " : k == 2 ? " + k + "_second(ui) : " + nth +
           "; };\n  " + g.out(y_, what.order) + "[i] = " + kernel_prefix + "faa_di_bruno(" + std::to_string(what.order) + ", f, " + u_k[0] + ", " + u_k[1] +
           ", " + u_k[2] + ", " + u_k[3] + ");\n}");
    return true;
  }

 private:
  // The memo's members in generated code, one set per block.
  std::string memo_name(Emitter& g, const std::string& part) const {
    const std::string n = std::to_string(memo_input_.size());
    if (part == "valid") return g.member("bool", "memo_valid", "= false");
    return g.member("std::array<double, " + n + ">", "memo_" + part) + ".data()";
  }
  const ElementwiseFunction& f_;
  Matrix memo_input_, memo_first_;  // u and f'(u) at the last output(), for functions with with_first
  bool memo_valid_ = false;
  InputPort u_;
  OutputPort y_;
};

const bool registered = [] {
  for (const auto& f : functions) {
    BlockDoc doc{.name = f.name,
                 .summary = std::string("element-wise ") + f.name,
                 .formula = f.formula,
                 .derivative_rule = f.nth ? "chain rule (Faa di Bruno) to order 4: dy = f'(u) .* du, ..."
                                          : "chain rule to order 2: dy = f'(u) .* du; d2y = f''(u) .* du.^2 + f'(u) .* d2u",
                 .inputs = {{"u", "any dense shape"}},
                 .outputs = {{"y", "shape of u"}},
                 .family = "math"};
    BlockRegistry::instance().add(doc, [&f](const Params& p) -> std::unique_ptr<Block> { return std::make_unique<Elementwise>(p, f); });
  }
  return true;
}();

}  // namespace
}  // namespace terminus
