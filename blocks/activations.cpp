// Activation functions of Zhang neural networks, applied element by element to the error E
// in the design formula dE/dt = -gain S(E) (eq. (1)).
//
// The family is one table: each activation below is a law that declares its parameters (with
// default, range and help), gives S and S' (for der() and Jacobians) and, where it has them,
// its square-root coordinates; the error monitor predicts its settling time from S alone.
// ActivationBlock<Law> makes a block of each, and TERMINUS_REGISTER_ACTIVATION reads the
// block's documentation off the law, so adding an activation is adding a law to this file
// (and its formula to the tests).
#include "blocks/activation.hpp"
#include "kernels/activation_laws.hpp"
#include "core/codegen/emitter.hpp"
#include "core/operating_point.hpp"
#include "core/registry.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace terminus {
namespace {

using kernels::sgn;
// What `terminus blocks NAME` prints above the parameters.
struct ActivationText {
  const char* name;
  const char* summary;
  const char* formula;
  const char* derivative_rule;
};

// "terminus::kernels::name(a, b, ...)": a law's kernel (kernels/activation_laws.hpp), in generated code.
std::string call(const std::string& name, std::initializer_list<std::string> arguments) {
  std::string text = std::string(kernel_prefix) + name + "(";
  bool first = true;
  for (const std::string& a : arguments) {
    text += (first ? "" : ", ") + a;
    first = false;
  }
  return text + ")";
}

// An exponent in generated code: a member of the model, not a literal, so that the compiler
// calls pow with it as the engine does (with a literal exponent it may take pow(a, 0.5) as
// sqrt(a), which can differ in the last bit).
std::string exponent(Emitter& g, double p) {
  return g.member("double", "exponent", "= " + literal(p));
}

// Slopes that are infinite at 0 (|e|^r with r < 1) are evaluated at max(|e|, epsilon); the
// block reports how often that happened.
class SlopeCap {
 public:
  explicit SlopeCap(const Params& p)
      : epsilon_(p.scalar("epsilon", 1e-8, Range::positive(), "S' is evaluated at max(|e|, epsilon), as S'(0) is infinite")) {}
  double operator()(double e) const {
    if (!(std::abs(e) >= epsilon_)) ++capped_;
    return kernels::capped_abs(e, epsilon_);
  }
  // The same, in generated code (which counts nothing).
  std::string code(const std::string& e) const { return call("capped_abs", {e, literal(epsilon_)}); }
  long count() const { return capped_; }
  void clear() { capped_ = 0; }
  void operating_point(StateArchive& a) { a("slope_capped", capped_); }

 private:
  double epsilon_;
  mutable long capped_ = 0;
};

// Square-root coordinates for |e|^r-type activations (0 < r < 1): e = phi(w) = |w|^(1/r) sgn(w),
// so |e|^r = |w|, and S(phi(w)) = a w + b |w|^q sgn(w) with q >= 1, smooth enough for Newton.
class PowerCoordinates final : public SquareRootCoordinates {
 public:
  PowerCoordinates(double r, double a, double b, double q) : r_(r), a_(a), b_(b), q_(q) {}
  double phi(double w) const override { return std::pow(std::abs(w), 1 / r_) * sgn(w); }
  double dphi(double w) const override { return (1 / r_) * std::pow(std::abs(w), 1 / r_ - 1); }
  double inverse(double e) const override { return std::pow(std::abs(e), r_) * sgn(e); }
  double smooth(double w) const override { return a_ * w + b_ * std::pow(std::abs(w), q_) * sgn(w); }
  double dsmooth(double w) const override { return a_ + (b_ == 0 ? 0.0 : b_ * q_ * std::pow(std::abs(w), q_ - 1)); }

 private:
  double r_, a_, b_, q_;
};

// The one block of the family. A law has `text`, a constructor from Params that declares its
// parameters, value(e) and slope(e); optionally `linear` (S(e) = e: der() at every order),
// a SlopeCap `cap` and coordinates(). Its settling times come from value() alone
// (blocks/settling_time.hpp).
template <class Law>
class ActivationBlock final : public Activation {
 public:
  explicit ActivationBlock(const Params& p) : law_(p) {
    e_ = declare_input("e");
    y_ = declare_output("y", shape_rules::dense_like(e_));
  }
  void check_shapes(const ShapeQuery& q) const override {
    if (q[e_].sparse) throw ShapeError("activations take dense inputs", {e_});
  }
  // Element i of the result from element i of each argument (Jacobian sparsity).
  Dependence dependence(const Context&, PortRef, PortRef) const override { return Dependence::elementwise; }
  void output(const Context& c) override {
    const auto e = c.in(e_);
    auto y = c.out(y_);
    for (Index i = 0; i < e.size(); ++i) y(i) = law_.value(e(i));
  }
  // dS(E)/dt = S'(E) .* dE
  void output_derivative(const Context& c, int order) override {
    if constexpr (is_linear) {
      c.dout(y_, order) = c.din(e_, order);
    } else {
      const auto e = c.in(e_);
      const auto de = c.din(e_, 1);
      auto y = c.dout(y_, 1);
      for (Index i = 0; i < e.size(); ++i) y(i) = law_.slope(e(i)) * de(i);
    }
  }
  int derivative_order() const override { return is_linear ? any_order : 1; }
  // The same loops, element by element, calling the law's kernels.
  bool emit(Emitter& g, const Emission& what) const override {
    g.include("kernels/activation_laws.hpp");
    const std::string n = std::to_string(g.input_shape(e_).size());
    const std::string e = g.in(e_);
    if (what.order == 0) {
      g.line("for (int i = 0; i < " + n + "; ++i) " + g.out(y_) + "[i] = " + law_.value_code(g, e + "[i]") + ";");
    } else if (is_linear) {
      g.line("for (int i = 0; i < " + n + "; ++i) " + g.out(y_, what.order) + "[i] = " + g.in(e_, what.order) + "[i];");
    } else {
      g.line("for (int i = 0; i < " + n + "; ++i) " + g.out(y_, 1) + "[i] = " + law_.slope_code(g, e + "[i]") + " * " + g.in(e_, 1) + "[i];");
    }
    return true;
  }
  const SquareRootCoordinates* square_root_coordinates() const override {
    if constexpr (requires { law_.coordinates(); }) return law_.coordinates();
    return nullptr;
  }
  double law(double e) const override { return law_.value(e); }
  bool homogeneous() const override { return is_linear; }
  std::vector<BlockStatistic> statistics() const override {
    if constexpr (requires { law_.cap; }) return {{"slope_capped", static_cast<double>(law_.cap.count())}};
    return {};
  }
  void reset() override {
    if constexpr (requires { law_.cap; }) law_.cap.clear();
  }
  void operating_point(const Context&, StateArchive& a) override {
    if constexpr (requires { law_.cap; }) law_.cap.operating_point(a);
  }

 private:
  static constexpr bool is_linear = requires { Law::linear; };
  Law law_;
  InputPort e_;
  OutputPort y_;
};

template <class Law>
BlockDoc activation_doc() {
  std::vector<ParamDoc> params;
  Law declared(Params::document(params));
  return {.name = Law::text.name,
          .summary = Law::text.summary,
          .formula = Law::text.formula,
          .derivative_rule = Law::text.derivative_rule,
          .inputs = {{"e", "any dense shape"}},
          .outputs = {{"y", "shape of e"}},
          .params = std::move(params),
          .family = "activations"};
}

#define TERMINUS_REGISTER_ACTIVATION(LAW)                                                        \
  static const ::terminus::detail::BlockRegistrar TERMINUS_CONCAT(registrar_, __LINE__)(        \
      activation_doc<LAW>(),                                                                     \
      [](const ::terminus::Params& p) -> std::unique_ptr<::terminus::Block> { return std::make_unique<ActivationBlock<LAW>>(p); })

// ---- the table ----------------------------------------------------------------------------------

struct Linear {
  static constexpr ActivationText text{"linear", "linear activation: the asymptotic network, eq. (29)",
                                       "S(e) = e; dE/dt = -rho E gives E(t) = E(0) exp(-rho t)", "dS = dE, at every order"};
  static constexpr bool linear = true;
  explicit Linear(const Params&) {}
  double value(double e) const { return kernels::linear_value(e); }
  double slope(double e) const { return kernels::linear_slope(e); }
  std::string value_code(Emitter&, const std::string& e) const { return call("linear_value", {e}); }
  std::string slope_code(Emitter&, const std::string& e) const { return call("linear_slope", {e}); }
};
TERMINUS_REGISTER_ACTIVATION(Linear);

// p an odd whole number >= 1: S = e^p. 0 < p < 1: S = |e|^p sgn(e), which settles in finite time.
struct Power {
  static constexpr ActivationText text{"power_activation", "power activation",
                                       "S(e) = |e|^p sgn(e): e^p for odd p; for 0 < p < 1 it settles in t = |e(0)|^(1-p) / (gain (1-p))",
                                       "dS = p |E|^(p-1) .* dE"};
  explicit Power(const Params& params) : p(params.scalar("p", 3.0, Range::positive(), "an odd whole number, or below 1")), cap(params) {
    const bool odd = p >= 1 && p == std::floor(p) && static_cast<long>(p) % 2 == 1;
    if (!odd && !(p < 1)) throw ParameterError("p", "parameter 'p' = " + std::to_string(p) + " must be an odd whole number, or in (0, 1)");
  }
  double value(double e) const { return kernels::power_value(e, p); }
  double slope(double e) const { return kernels::power_slope(p < 1 ? cap(e) : std::abs(e), p); }
  std::string value_code(Emitter& g, const std::string& e) const { return call("power_value", {e, exponent(g, p)}); }
  std::string slope_code(Emitter& g, const std::string& e) const { return call("power_slope", {p < 1 ? cap.code(e) : "std::abs(" + e + ")", exponent(g, p)}); }
  // For 0 < p < 1, e = |w|^(1/p) sgn(w) and S(phi(w)) = w.
  const SquareRootCoordinates* coordinates() const { return p < 1 ? &square_root : nullptr; }

  double p;
  SlopeCap cap;
  PowerCoordinates square_root{p < 1 ? p : 0.5, 1.0, 0.0, 1.0};
};
TERMINUS_REGISTER_ACTIVATION(Power);

struct BipolarSigmoid {
  static constexpr ActivationText text{"bipolar_sigmoid", "bipolar sigmoid activation",
                                       "S(e) = (1 + exp(-xi))/(1 - exp(-xi)) * (1 - exp(-xi e))/(1 + exp(-xi e))", "dS = S'(E) .* dE"};
  explicit BipolarSigmoid(const Params& p)
      : xi(p.scalar("xi", 4.0, Range::closed(1.0, 100.0), "steepness")), scale((1 + std::exp(-xi)) / (1 - std::exp(-xi))) {}
  double value(double e) const { return kernels::bipolar_sigmoid_value(e, xi, scale); }
  double slope(double e) const { return kernels::bipolar_sigmoid_slope(e, xi, scale); }
  std::string value_code(Emitter&, const std::string& e) const { return call("bipolar_sigmoid_value", {e, literal(xi), literal(scale)}); }
  std::string slope_code(Emitter&, const std::string& e) const { return call("bipolar_sigmoid_slope", {e, literal(xi), literal(scale)}); }

  double xi, scale;
};
TERMINUS_REGISTER_ACTIVATION(BipolarSigmoid);

struct PowerSigmoid {
  static constexpr ActivationText text{"power_sigmoid", "power-sigmoid activation",
                                       "S(e) = e^p for |e| >= 1, the bipolar sigmoid with xi otherwise", "dS = S'(E) .* dE"};
  explicit PowerSigmoid(const Params& params)
      : xi(params.scalar("xi", 4.0, Range::closed(1.0, 100.0), "sigmoid steepness")),
        p(params.integer("p", 3, 3, 99, "odd power")),
        scale((1 + std::exp(-xi)) / (1 - std::exp(-xi))) {
    if (p % 2 == 0) throw ParameterError("p", "parameter 'p' must be odd");
  }
  double value(double e) const { return kernels::power_sigmoid_value(e, xi, static_cast<double>(p), scale); }
  double slope(double e) const { return kernels::power_sigmoid_slope(e, xi, static_cast<double>(p), scale); }
  std::string value_code(Emitter& g, const std::string& e) const {
    return call("power_sigmoid_value", {e, literal(xi), exponent(g, static_cast<double>(p)), literal(scale)});
  }
  std::string slope_code(Emitter& g, const std::string& e) const {
    return call("power_sigmoid_slope", {e, literal(xi), exponent(g, static_cast<double>(p)), literal(scale)});
  }

  double xi;
  long p;
  double scale;
};
TERMINUS_REGISTER_ACTIVATION(PowerSigmoid);

struct HyperbolicSine {
  static constexpr ActivationText text{"hyperbolic_sine", "hyperbolic sine activation", "S(e) = (exp(xi e) - exp(-xi e)) / 2",
                                       "dS = xi cosh(xi E) .* dE"};
  explicit HyperbolicSine(const Params& p) : xi(p.scalar("xi", 1.0, Range{0.0, 50.0, true, false}, "steepness")) {}
  double value(double e) const { return kernels::hyperbolic_sine_value(e, xi); }
  double slope(double e) const { return kernels::hyperbolic_sine_slope(e, xi); }
  std::string value_code(Emitter&, const std::string& e) const { return call("hyperbolic_sine_value", {e, literal(xi)}); }
  std::string slope_code(Emitter&, const std::string& e) const { return call("hyperbolic_sine_slope", {e, literal(xi)}); }

  double xi;
};
TERMINUS_REGISTER_ACTIVATION(HyperbolicSine);

struct PowerSum {
  static constexpr ActivationText text{"power_sum", "power-sum activation", "S(e) = sum_{k=1..n} e^(2k-1)",
                                       "dS = sum (2k-1) E^(2k-2) .* dE"};
  explicit PowerSum(const Params& p) : terms(p.integer("n", 2, 1, 50, "number of terms")) {}
  double value(double e) const { return kernels::power_sum_value(e, terms); }
  double slope(double e) const { return kernels::power_sum_slope(e, terms); }
  std::string value_code(Emitter&, const std::string& e) const { return call("power_sum_value", {e, std::to_string(terms)}); }
  std::string slope_code(Emitter&, const std::string& e) const { return call("power_sum_slope", {e, std::to_string(terms)}); }

  long terms;
};
TERMINUS_REGISTER_ACTIVATION(PowerSum);

struct SignBiPower {
  static constexpr ActivationText text{"sign_bi_power", "sign-bi-power activation: finite-time convergence",
                                       "S(e) = (|e|^r + |e|^(1/r)) sgn(e) / 2; settles within 2 |e(0)|^(1-r) / (gain (1-r))",
                                       "dS = (r |E|^(r-1) + |E|^(1/r-1)/r)/2 .* dE"};
  explicit SignBiPower(const Params& p) : r(p.scalar("r", 0.5, Range::open(0.0, 1.0), "exponent")), cap(p) {}
  double value(double e) const { return kernels::sign_bi_power_value(e, r); }
  double slope(double e) const { return kernels::sign_bi_power_slope(cap(e), r); }
  std::string value_code(Emitter& g, const std::string& e) const { return call("sign_bi_power_value", {e, exponent(g, r)}); }
  std::string slope_code(Emitter& g, const std::string& e) const { return call("sign_bi_power_slope", {cap.code(e), exponent(g, r)}); }
  // e = |w|^(1/r) sgn(w): S(phi(w)) = (w + |w|^(1/r^2) sgn(w)) / 2.
  const SquareRootCoordinates* coordinates() const { return &square_root; }

  double r;
  SlopeCap cap;
  PowerCoordinates square_root{r, 0.5, 0.5, 1 / (r * r)};
};
TERMINUS_REGISTER_ACTIVATION(SignBiPower);

struct WeightedSignBiPower {
  static constexpr ActivationText text{"weighted_sign_bi_power", "weighted sign-bi-power activation",
                                       "S(e) = k1 |e|^r sgn(e) + k2 e + k3 |e|^(1/r) sgn(e)",
                                       "dS = (k1 r |E|^(r-1) + k2 + k3/r |E|^(1/r-1)) .* dE"};
  explicit WeightedSignBiPower(const Params& p)
      : r(p.scalar("r", 0.5, Range::open(0.0, 1.0), "exponent")),
        k1(p.scalar("k1", 1.0, Range::non_negative(), "weight of |e|^r")),
        k2(p.scalar("k2", 1.0, Range::non_negative(), "weight of e")),
        k3(p.scalar("k3", 1.0, Range::non_negative(), "weight of |e|^(1/r)")),
        cap(p) {}
  double value(double e) const { return kernels::weighted_sign_bi_power_value(e, r, k1, k2, k3); }
  double slope(double e) const { return kernels::weighted_sign_bi_power_slope(k1 > 0 ? cap(e) : std::abs(e), r, k1, k2, k3); }
  std::string value_code(Emitter& g, const std::string& e) const {
    return call("weighted_sign_bi_power_value", {e, exponent(g, r), literal(k1), literal(k2), literal(k3)});
  }
  std::string slope_code(Emitter& g, const std::string& e) const {
    return call("weighted_sign_bi_power_slope", {k1 > 0 ? cap.code(e) : "std::abs(" + e + ")", exponent(g, r), literal(k1), literal(k2), literal(k3)});
  }

  double r, k1, k2, k3;
  SlopeCap cap;
};
TERMINUS_REGISTER_ACTIVATION(WeightedSignBiPower);

struct Tunable {
  static constexpr ActivationText text{"tunable", "tunable finite-time activation",
                                       "S(e) = k1 |e|^r sgn(e) + k2 e; settles at ln(1 + k2 |e(0)|^(1-r) / k1) / (gain k2 (1-r))",
                                       "dS = (k1 r |E|^(r-1) + k2) .* dE"};
  explicit Tunable(const Params& p)
      : r(p.scalar("r", 0.5, Range::open(0.0, 1.0), "exponent")),
        k1(p.scalar("k1", 1.0, Range::positive(), "weight of |e|^r")),
        k2(p.scalar("k2", 1.0, Range::non_negative(), "weight of e")),
        cap(p) {}
  double value(double e) const { return kernels::tunable_value(e, r, k1, k2); }
  double slope(double e) const { return kernels::tunable_slope(cap(e), r, k1, k2); }
  std::string value_code(Emitter& g, const std::string& e) const { return call("tunable_value", {e, exponent(g, r), literal(k1), literal(k2)}); }
  std::string slope_code(Emitter& g, const std::string& e) const { return call("tunable_slope", {cap.code(e), exponent(g, r), literal(k1), literal(k2)}); }

  double r, k1, k2;
  SlopeCap cap;
};
TERMINUS_REGISTER_ACTIVATION(Tunable);

struct Saturation {
  static constexpr ActivationText text{"saturation", "saturation: linear inside the limit, constant outside",
                                       "S(e) = min(max(e, -limit), limit)", "dS = dE inside the limit, 0 outside"};
  explicit Saturation(const Params& p) : limit(p.scalar("limit", 1.0, Range::positive(), "the largest |S|")) {}
  double value(double e) const { return kernels::saturation_value(e, limit); }
  double slope(double e) const { return kernels::saturation_slope(e, limit); }
  std::string value_code(Emitter&, const std::string& e) const { return call("saturation_value", {e, literal(limit)}); }
  std::string slope_code(Emitter&, const std::string& e) const { return call("saturation_slope", {e, literal(limit)}); }

  double limit;
};
TERMINUS_REGISTER_ACTIVATION(Saturation);

// Eq. (13): S(e) = sqrt(|e| / (|e| + 1/delta)) sgn(e), 0 < delta < 1: bounded by 1, and with
// dE/dt = -kappa S(E) every element reaches 0 at the time of eq. (18).
// S'(e) = (1/delta) / (2 sqrt|e| (|e| + 1/delta)^(3/2)) is unbounded at 0.
struct Terminal {
  static constexpr ActivationText text{"terminal", "finite-value terminal activation of the paper, eq. (13)",
                                       "S(e) = sqrt(|e| / (|e| + 1/delta)) sgn(e); settles at t_s of eq. (18)",
                                       "dS = S'(E) .* dE, S'(e) = (1/delta) / (2 sqrt|e| (|e| + 1/delta)^1.5)"};
  explicit Terminal(const Params& p)
      : delta(p.scalar("delta", 0.5, Range::open(0.0, 1.0), "shape")), inverse_delta(1.0 / delta), cap(p), square_root(inverse_delta) {}
  double value(double e) const { return kernels::terminal_value(e, inverse_delta); }
  double slope(double e) const { return kernels::terminal_slope(cap(e), inverse_delta); }
  std::string value_code(Emitter&, const std::string& e) const { return call("terminal_value", {e, literal(inverse_delta)}); }
  std::string slope_code(Emitter&, const std::string& e) const { return call("terminal_slope", {cap.code(e), literal(inverse_delta)}); }
  const SquareRootCoordinates* coordinates() const { return &square_root; }

  // e = phi(w) = w|w|, so S(phi(w)) = w / sqrt(w^2 + 1/delta): smooth, with slope 1/sqrt(1/delta) at 0.
  class SquareRoot final : public SquareRootCoordinates {
   public:
    explicit SquareRoot(double inverse_delta) : inverse_delta_(inverse_delta) {}
    double phi(double w) const override { return w * std::abs(w); }
    double dphi(double w) const override { return 2 * std::abs(w); }
    double inverse(double e) const override { return std::sqrt(std::abs(e)) * sgn(e); }
    double smooth(double w) const override { return w / std::sqrt(w * w + inverse_delta_); }
    double dsmooth(double w) const override {
      const double b = w * w + inverse_delta_;
      return inverse_delta_ / (b * std::sqrt(b));
    }

   private:
    double inverse_delta_;
  };

  double delta, inverse_delta;
  SlopeCap cap;
  SquareRoot square_root;
};
TERMINUS_REGISTER_ACTIVATION(Terminal);

}  // namespace
}  // namespace terminus
