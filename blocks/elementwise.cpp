// Element-wise functions of a signal: sin, cos, exp, ... each with its derivatives
// (f', f'', and up to the fourth where they have a closed form), so der() passes through
// them by the chain rule (Faa di Bruno's formula) to second order, or fourth.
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

// sin^(k)(u) = sin(u + k pi/2), and alike for cos; exp, sinh, cosh repeat.
double sin_nth(double u, int k) { return std::sin(u + k * M_PI / 2); }
double cos_nth(double u, int k) { return std::cos(u + k * M_PI / 2); }
double exp_nth(double u, int) { return std::exp(u); }
double sinh_nth(double u, int k) { return k % 2 ? std::cosh(u) : std::sinh(u); }
double cosh_nth(double u, int k) { return k % 2 ? std::sinh(u) : std::cosh(u); }
// log^(k)(u) = (-1)^(k-1) (k-1)! / u^k
double log_nth(double u, int k) {
  double factorial = 1;
  for (int i = 2; i < k; ++i) factorial *= i;
  return (k % 2 ? 1 : -1) * factorial / std::pow(u, k);
}
// sqrt^(k)(u) = (1/2)(1/2 - 1)...(1/2 - k + 1) u^(1/2 - k)
double sqrt_nth(double u, int k) {
  double c = 1;
  for (int i = 0; i < k; ++i) c *= 0.5 - i;
  return c * std::pow(u, 0.5 - k);
}

// GCC turns a sin and a cos of the same argument into one sincos call.
void sin_with_first(double u, double& f, double& first) {
  f = std::sin(u);
  first = std::cos(u);
}
void cos_with_first(double u, double& f, double& first) {
  f = std::cos(u);
  first = -std::sin(u);
}
void exp_with_first(double u, double& f, double& first) { f = first = std::exp(u); }

double sec2(double u) { return 1.0 / (std::cos(u) * std::cos(u)); }

const ElementwiseFunction functions[] = {
    {"sin", "y = sin(u)", [](double u) { return std::sin(u); }, [](double u) { return std::cos(u); }, [](double u) { return -std::sin(u); }, sin_nth, sin_with_first},
    {"cos", "y = cos(u)", [](double u) { return std::cos(u); }, [](double u) { return -std::sin(u); }, [](double u) { return -std::cos(u); }, cos_nth, cos_with_first},
    {"tan", "y = tan(u)", [](double u) { return std::tan(u); }, sec2, [](double u) { return 2 * std::tan(u) * sec2(u); }},
    {"exp", "y = exp(u)", [](double u) { return std::exp(u); }, [](double u) { return std::exp(u); }, [](double u) { return std::exp(u); }, exp_nth, exp_with_first},
    {"log", "y = log(u), natural logarithm", [](double u) { return std::log(u); }, [](double u) { return 1 / u; }, [](double u) { return -1 / (u * u); }, log_nth},
    {"sqrt", "y = sqrt(u)", [](double u) { return std::sqrt(u); }, [](double u) { return 0.5 / std::sqrt(u); }, [](double u) { return -0.25 / (u * std::sqrt(u)); }, sqrt_nth},
    {"tanh", "y = tanh(u)", [](double u) { return std::tanh(u); }, [](double u) { double t = std::tanh(u); return 1 - t * t; },
     [](double u) { double t = std::tanh(u); return -2 * t * (1 - t * t); }},
    {"sinh", "y = sinh(u)", [](double u) { return std::sinh(u); }, [](double u) { return std::cosh(u); }, [](double u) { return std::sinh(u); }, sinh_nth},
    {"cosh", "y = cosh(u)", [](double u) { return std::cosh(u); }, [](double u) { return std::sinh(u); }, [](double u) { return std::cosh(u); }, cosh_nth},
    {"atan", "y = atan(u)", [](double u) { return std::atan(u); }, [](double u) { return 1 / (1 + u * u); },
     [](double u) { return -2 * u / ((1 + u * u) * (1 + u * u)); }},
};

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
      const double x = u(i), u1 = d(1, i), u2 = d(2, i), u3 = d(3, i), u4 = d(4, i);
      auto f = [&](int k) { return k == 1 ? (memo ? memo_first_(i) : f_.first(x)) : k == 2 ? f_.second(x) : f_.nth(x, k); };
      switch (order) {
        case 1: y(i) = f(1) * u1; break;
        case 2: y(i) = f(2) * u1 * u1 + f(1) * u2; break;
        case 3: y(i) = f(3) * u1 * u1 * u1 + 3 * f(2) * u1 * u2 + f(1) * u3; break;
        default: y(i) = f(4) * u1 * u1 * u1 * u1 + 6 * f(3) * u1 * u1 * u2 + f(2) * (3 * u2 * u2 + 4 * u1 * u3) + f(1) * u4; break;
      }
    }
  }
  int derivative_order() const override { return f_.nth ? 4 : 2; }

 private:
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
