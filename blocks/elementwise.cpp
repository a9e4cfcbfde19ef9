// Element-wise functions of a signal: sin, cos, exp, ... each with its first and second
// derivative, so der() passes through them to second order (der(der(r)) of a path).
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
};

double sec2(double u) { return 1.0 / (std::cos(u) * std::cos(u)); }
double sign(double u) { return static_cast<double>((u > 0) - (u < 0)); }

const ElementwiseFunction functions[] = {
    {"sin", "y = sin(u)", [](double u) { return std::sin(u); }, [](double u) { return std::cos(u); }, [](double u) { return -std::sin(u); }},
    {"cos", "y = cos(u)", [](double u) { return std::cos(u); }, [](double u) { return -std::sin(u); }, [](double u) { return -std::cos(u); }},
    {"tan", "y = tan(u)", [](double u) { return std::tan(u); }, sec2, [](double u) { return 2 * std::tan(u) * sec2(u); }},
    {"exp", "y = exp(u)", [](double u) { return std::exp(u); }, [](double u) { return std::exp(u); }, [](double u) { return std::exp(u); }},
    {"log", "y = log(u), natural logarithm", [](double u) { return std::log(u); }, [](double u) { return 1 / u; }, [](double u) { return -1 / (u * u); }},
    {"sqrt", "y = sqrt(u)", [](double u) { return std::sqrt(u); }, [](double u) { return 0.5 / std::sqrt(u); }, [](double u) { return -0.25 / (u * std::sqrt(u)); }},
    {"abs", "y = |u|", [](double u) { return std::abs(u); }, sign, [](double) { return 0.0; }},
    {"sign", "y = sgn(u)", sign, [](double) { return 0.0; }, [](double) { return 0.0; }},
    {"tanh", "y = tanh(u)", [](double u) { return std::tanh(u); }, [](double u) { double t = std::tanh(u); return 1 - t * t; },
     [](double u) { double t = std::tanh(u); return -2 * t * (1 - t * t); }},
    {"sinh", "y = sinh(u)", [](double u) { return std::sinh(u); }, [](double u) { return std::cosh(u); }, [](double u) { return std::sinh(u); }},
    {"cosh", "y = cosh(u)", [](double u) { return std::cosh(u); }, [](double u) { return std::sinh(u); }, [](double u) { return std::cosh(u); }},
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
  void output(const Context& c) override { c.out(y_) = c.in(u_).unaryExpr(f_.value); }
  // Chain rule: dy = f'(u) du; d2y = f''(u) du^2 + f'(u) d2u
  void output_derivative(const Context& c, int order) override {
    const Matrix& u = c.in(u_);
    const Matrix& du = c.din(u_, 1);
    Matrix& y = c.dout(y_, order);
    if (order == 1) {
      y = u.unaryExpr(f_.first).cwiseProduct(du);
    } else {
      y = u.unaryExpr(f_.second).cwiseProduct(du.cwiseProduct(du));
      if (!c.din_is_zero(u_, 2)) y += u.unaryExpr(f_.first).cwiseProduct(c.din(u_, 2));
    }
  }
  int derivative_order() const override { return 2; }

 private:
  const ElementwiseFunction& f_;
  InputPort u_;
  OutputPort y_;
};

const bool registered = [] {
  for (const auto& f : functions) {
    BlockDoc doc{.name = f.name,
                 .summary = std::string("element-wise ") + f.name,
                 .formula = f.formula,
                 .derivative_rule = "dy = f'(u) .* du; second order f''(u) .* du.^2 + f'(u) .* d2u",
                 .inputs = {{"u", "any dense shape"}},
                 .outputs = {{"y", "shape of u"}},
                 .family = "math"};
    BlockRegistry::instance().add(doc, [&f](const Params& p) -> std::unique_ptr<Block> { return std::make_unique<Elementwise>(p, f); });
  }
  return true;
}();

}  // namespace
}  // namespace terminus
