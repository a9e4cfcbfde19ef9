// Activation functions of Zhang neural networks, applied element by element to the
// error E in the design formula dE/dt = -gain * S(E). Each gives S and its slope S'
// (for der() and Jacobians); the formulas are in each block's documentation.
#include "blocks/settling_time.hpp"
#include "core/registry.hpp"

#include <algorithm>
#include <cmath>

namespace terminus {
namespace {

double sgn(double e) { return static_cast<double>((e > 0) - (e < 0)); }

// An element-wise activation given by S and S'; each subclass gives the formulas.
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
  // y = f(e) element-wise, for an output() that calls its own (final) S without a virtual call.
  template <class F>
  void apply(const Context& c, F f) const {
    const Matrix& e = c.in(e_);
    Matrix& y = c.out(y_);
    for (Index i = 0; i < e.size(); ++i) y(i) = f(e(i));
  }

  InputPort e_;
  OutputPort y_;
};

// Slopes that are infinite at 0 (|e|^r with r < 1) are evaluated at max(|e|, epsilon),
// and the block counts how often that happened.
class SlopeCapped : public Activation {
 public:
  explicit SlopeCapped(const Params& p) : epsilon_(p.scalar("epsilon", 1e-8, Range::positive())) {}
  std::vector<BlockStatistic> statistics() const override { return {{"slope_capped", static_cast<double>(capped_)}}; }
  void reset() override { capped_ = 0; }

 protected:
  double capped(double e) const {
    const double a = std::abs(e);
    if (a >= epsilon_) return a;
    ++capped_;
    return epsilon_;
  }
  double epsilon_;
  mutable long capped_ = 0;
};

// Square-root coordinates for |e|^r-type activations (0 < r < 1): e = phi(w) = |w|^(1/r) sgn(w),
// so |e|^r = |w|, and S(phi(w)) = a w + b |w|^q sgn(w) with q >= 1, smooth enough for Newton.
class PowerCoordinates final : public RegularisingMap {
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

const ParamDoc epsilon_doc{"epsilon", "1e-8", "S' is evaluated at max(|e|, epsilon), since S'(0) is infinite"};

// ---- linear ---------------------------------------------------------------
class Linear final : public Activation {
 public:
  explicit Linear(const Params&) {}
  void output(const Context& c) override { c.out(y_) = c.in(e_); }
  double value(double e) const override { return e; }
  double slope(double) const override { return 1.0; }
  void output_derivative(const Context& c, int order) override { c.dout(y_, order) = c.din(e_, order); }
  int derivative_order() const override { return any_order; }
};
TERMINUS_REGISTER_BLOCK(Linear, {.name = "linear",
                                 .summary = "linear activation: the asymptotic network, eq. (29)",
                                 .formula = "S(e) = e; dE/dt = -rho E gives E(t) = E(0) exp(-rho t)",
                                 .derivative_rule = "dS = dE, at every order",
                                 .inputs = {{"e", "any dense shape"}},
                                 .outputs = {{"y", "shape of e"}},
                                 .family = "activations"});

// ---- power ----------------------------------------------------------------
// p an odd whole number >= 1: S = e^p. 0 < p < 1: S = |e|^p sgn(e), which settles in finite time.
class Power final : public SlopeCapped {
 public:
  explicit Power(const Params& params) : SlopeCapped(params), p_(params.scalar("p", 3.0, Range::positive())) {
    const bool odd = p_ >= 1 && p_ == std::floor(p_) && static_cast<long>(p_) % 2 == 1;
    if (!odd && !(p_ < 1)) throw ParameterError("p", "parameter 'p' = " + std::to_string(p_) + " must be an odd whole number, or in (0, 1)");
  }
  double value(double e) const override { return sgn(e) * std::pow(std::abs(e), p_); }
  double slope(double e) const override { return p_ * std::pow(p_ < 1 ? capped(e) : std::abs(e), p_ - 1); }
  // For 0 < p < 1, e = |w|^(1/p) sgn(w) and S(phi(w)) = w.
  const RegularisingMap* regularising_map() const override { return p_ < 1 ? &coordinates_ : nullptr; }

 private:
  double p_;
  PowerCoordinates coordinates_{p_ < 1 ? p_ : 0.5, 1.0, 0.0, 1.0};
};
TERMINUS_REGISTER_BLOCK(Power, {.name = "power_activation",
                                .summary = "power activation",
                                .formula = "S(e) = |e|^p sgn(e): e^p for odd p; for 0 < p < 1 it settles in t = |e(0)|^(1-p) / (gain (1-p))",
                                .derivative_rule = "dS = p |E|^(p-1) .* dE",
                                .inputs = {{"e", "any dense shape"}},
                                .outputs = {{"y", "shape of e"}},
                                .params = {{"p", "3", "odd whole number, or in (0, 1)"}, epsilon_doc},
                                .family = "activations"});

// ---- bipolar sigmoid --------------------------------------------------------
class BipolarSigmoid final : public Activation {
 public:
  explicit BipolarSigmoid(const Params& p) : xi_(p.scalar("xi", 4.0, Range{1.0, 100.0, false, false})) {
    scale_ = (1 + std::exp(-xi_)) / (1 - std::exp(-xi_));
  }
  double value(double e) const override { return scale_ * std::tanh(xi_ * e / 2); }
  double slope(double e) const override {
    const double th = std::tanh(xi_ * e / 2);
    return scale_ * xi_ / 2 * (1 - th * th);
  }

 private:
  double xi_, scale_;
};
TERMINUS_REGISTER_BLOCK(BipolarSigmoid, {.name = "bipolar_sigmoid",
                                         .summary = "bipolar sigmoid activation",
                                         .formula = "S(e) = (1 + exp(-xi))/(1 - exp(-xi)) * (1 - exp(-xi e))/(1 + exp(-xi e))",
                                         .derivative_rule = "dS = S'(E) .* dE",
                                         .inputs = {{"e", "any dense shape"}},
                                         .outputs = {{"y", "shape of e"}},
                                         .params = {{"xi", "4", "steepness, in [1, 100]"}},
                                         .family = "activations"});

// ---- power-sigmoid ----------------------------------------------------------
class PowerSigmoid final : public Activation {
 public:
  explicit PowerSigmoid(const Params& p)
      : xi_(p.scalar("xi", 4.0, Range{1.0, 100.0, false, false})), p_(p.integer("p", 3, 3, 99)) {
    if (p_ % 2 == 0) throw ParameterError("p", "parameter 'p' must be odd");
    scale_ = (1 + std::exp(-xi_)) / (1 - std::exp(-xi_));
  }
  double value(double e) const override { return std::abs(e) >= 1 ? std::pow(e, static_cast<double>(p_)) : scale_ * std::tanh(xi_ * e / 2); }
  double slope(double e) const override {
    if (std::abs(e) >= 1) return static_cast<double>(p_) * std::pow(e, static_cast<double>(p_ - 1));
    const double th = std::tanh(xi_ * e / 2);
    return scale_ * xi_ / 2 * (1 - th * th);
  }

 private:
  double xi_;
  long p_;
  double scale_;
};
TERMINUS_REGISTER_BLOCK(PowerSigmoid, {.name = "power_sigmoid",
                                       .summary = "power-sigmoid activation",
                                       .formula = "S(e) = e^p for |e| >= 1, the bipolar sigmoid with xi otherwise",
                                       .derivative_rule = "dS = S'(E) .* dE",
                                       .inputs = {{"e", "any dense shape"}},
                                       .outputs = {{"y", "shape of e"}},
                                       .params = {{"xi", "4", "sigmoid steepness, in [1, 100]"}, {"p", "3", "odd power >= 3"}},
                                       .family = "activations"});

// ---- hyperbolic sine -----------------------------------------------------------
class HyperbolicSine final : public Activation {
 public:
  explicit HyperbolicSine(const Params& p) : xi_(p.scalar("xi", 1.0, Range{0.0, 50.0, true, false})) {}
  double value(double e) const override { return std::sinh(xi_ * e); }
  double slope(double e) const override { return xi_ * std::cosh(xi_ * e); }

 private:
  double xi_;
};
TERMINUS_REGISTER_BLOCK(HyperbolicSine, {.name = "hyperbolic_sine",
                                         .summary = "hyperbolic sine activation",
                                         .formula = "S(e) = (exp(xi e) - exp(-xi e)) / 2",
                                         .derivative_rule = "dS = xi cosh(xi E) .* dE",
                                         .inputs = {{"e", "any dense shape"}},
                                         .outputs = {{"y", "shape of e"}},
                                         .params = {{"xi", "1", "in (0, 50]"}},
                                         .family = "activations"});

// ---- power-sum ----------------------------------------------------------------
class PowerSum final : public Activation {
 public:
  explicit PowerSum(const Params& p) : terms_(p.integer("n", 2, 1, 50)) {}
  double value(double e) const override {
    double s = 0, power = e;
    for (long k = 1; k <= terms_; ++k, power *= e * e) s += power;
    return s;
  }
  double slope(double e) const override {
    double s = 0, power = 1;
    for (long k = 1; k <= terms_; ++k, power *= e * e) s += static_cast<double>(2 * k - 1) * power;
    return s;
  }

 private:
  long terms_;
};
TERMINUS_REGISTER_BLOCK(PowerSum, {.name = "power_sum",
                                   .summary = "power-sum activation",
                                   .formula = "S(e) = sum_{k=1..n} e^(2k-1)",
                                   .derivative_rule = "dS = sum (2k-1) E^(2k-2) .* dE",
                                   .inputs = {{"e", "any dense shape"}},
                                   .outputs = {{"y", "shape of e"}},
                                   .params = {{"n", "2", "number of terms, 1 to 50"}},
                                   .family = "activations"});

// ---- sign-bi-power ---------------------------------------------------------------
class SignBiPower final : public SlopeCapped {
 public:
  explicit SignBiPower(const Params& p) : SlopeCapped(p), r_(p.scalar("r", 0.5, Range::open(0.0, 1.0))) {}
  double value(double e) const override {
    const double a = std::abs(e);
    return 0.5 * (std::pow(a, r_) + std::pow(a, 1 / r_)) * sgn(e);
  }
  double slope(double e) const override {
    const double a = capped(e);
    return 0.5 * (r_ * std::pow(a, r_ - 1) + (1 / r_) * std::pow(a, 1 / r_ - 1));
  }
  // e = |w|^(1/r) sgn(w): S(phi(w)) = (w + |w|^(1/r^2) sgn(w)) / 2.
  const RegularisingMap* regularising_map() const override { return &coordinates_; }

 private:
  double r_;
  PowerCoordinates coordinates_{r_, 0.5, 0.5, 1 / (r_ * r_)};
};
TERMINUS_REGISTER_BLOCK(SignBiPower, {.name = "sign_bi_power",
                                      .summary = "sign-bi-power activation: finite-time convergence",
                                      .formula = "S(e) = (|e|^r + |e|^(1/r)) sgn(e) / 2; settles within 2 |e(0)|^(1-r) / (gain (1-r))",
                                      .derivative_rule = "dS = (r |E|^(r-1) + |E|^(1/r-1)/r)/2 .* dE",
                                      .inputs = {{"e", "any dense shape"}},
                                      .outputs = {{"y", "shape of e"}},
                                      .params = {{"r", "0.5", "in (0, 1)"}, epsilon_doc},
                                      .family = "activations"});

// ---- weighted sign-bi-power ----------------------------------------------------------
class WeightedSignBiPower final : public SlopeCapped {
 public:
  explicit WeightedSignBiPower(const Params& p)
      : SlopeCapped(p),
        r_(p.scalar("r", 0.5, Range::open(0.0, 1.0))),
        k1_(p.scalar("k1", 1.0, Range::non_negative())),
        k2_(p.scalar("k2", 1.0, Range::non_negative())),
        k3_(p.scalar("k3", 1.0, Range::non_negative())) {}
  double value(double e) const override {
    const double a = std::abs(e);
    return (k1_ * std::pow(a, r_) + k3_ * std::pow(a, 1 / r_)) * sgn(e) + k2_ * e;
  }
  double slope(double e) const override {
    const double a = k1_ > 0 ? capped(e) : std::abs(e);
    return k1_ * r_ * std::pow(a, r_ - 1) + k2_ + k3_ / r_ * std::pow(a, 1 / r_ - 1);
  }

 private:
  double r_, k1_, k2_, k3_;
};
TERMINUS_REGISTER_BLOCK(WeightedSignBiPower, {.name = "weighted_sign_bi_power",
                                              .summary = "weighted sign-bi-power activation",
                                              .formula = "S(e) = k1 |e|^r sgn(e) + k2 e + k3 |e|^(1/r) sgn(e)",
                                              .derivative_rule = "dS = (k1 r |E|^(r-1) + k2 + k3/r |E|^(1/r-1)) .* dE",
                                              .inputs = {{"e", "any dense shape"}},
                                              .outputs = {{"y", "shape of e"}},
                                              .params = {{"r", "0.5", "in (0, 1)"},
                                                         {"k1", "1", ">= 0"},
                                                         {"k2", "1", ">= 0"},
                                                         {"k3", "1", ">= 0"},
                                                         epsilon_doc},
                                              .family = "activations"});

// ---- tunable ---------------------------------------------------------------------------
class Tunable final : public SlopeCapped {
 public:
  explicit Tunable(const Params& p)
      : SlopeCapped(p),
        r_(p.scalar("r", 0.5, Range::open(0.0, 1.0))),
        k1_(p.scalar("k1", 1.0, Range::positive())),
        k2_(p.scalar("k2", 1.0, Range::non_negative())) {}
  double value(double e) const override { return k1_ * std::pow(std::abs(e), r_) * sgn(e) + k2_ * e; }
  double slope(double e) const override { return k1_ * r_ * std::pow(capped(e), r_ - 1) + k2_; }

 private:
  double r_, k1_, k2_;
};
TERMINUS_REGISTER_BLOCK(Tunable, {.name = "tunable",
                                  .summary = "tunable finite-time activation",
                                  .formula = "S(e) = k1 |e|^r sgn(e) + k2 e",
                                  .derivative_rule = "dS = (k1 r |E|^(r-1) + k2) .* dE",
                                  .inputs = {{"e", "any dense shape"}},
                                  .outputs = {{"y", "shape of e"}},
                                  .params = {{"r", "0.5", "in (0, 1)"}, {"k1", "1", "> 0"}, {"k2", "1", ">= 0"}, epsilon_doc},
                                  .family = "activations"});

// ---- saturation --------------------------------------------------------------------------
class Saturation final : public Activation {
 public:
  explicit Saturation(const Params& p) : limit_(p.scalar("limit", 1.0, Range::positive())) {}
  double value(double e) const override { return std::clamp(e, -limit_, limit_); }
  double slope(double e) const override { return std::abs(e) < limit_ ? 1.0 : 0.0; }

 private:
  double limit_;
};
TERMINUS_REGISTER_BLOCK(Saturation, {.name = "saturation",
                                     .summary = "saturation: linear inside the limit, constant outside",
                                     .formula = "S(e) = min(max(e, -limit), limit)",
                                     .derivative_rule = "dS = dE inside the limit, 0 outside",
                                     .inputs = {{"e", "any dense shape"}},
                                     .outputs = {{"y", "shape of e"}},
                                     .params = {{"limit", "1", "> 0"}},
                                     .family = "activations"});

// ---- terminal, eq. (13) --------------------------------------------------------------------
// S(e) = sqrt(|e| / (|e| + 1/delta)) sgn(e), 0 < delta < 1: bounded by 1, and with
// dE/dt = -kappa S(E) every element reaches 0 at the time of eq. (18).
// S'(e) = (1/delta) / (2 sqrt|e| (|e| + 1/delta)^(3/2)) is unbounded at 0.
class Terminal final : public SlopeCapped {
 public:
  explicit Terminal(const Params& p)
      : SlopeCapped(p), delta_(p.scalar("delta", 0.5, Range::open(0.0, 1.0))), inverse_delta_(1.0 / delta_) {}
  void output(const Context& c) override {
    apply(c, [this](double e) { return Terminal::value(e); });
  }
  double value(double e) const override {
    const double a = std::abs(e);
    return std::copysign(std::sqrt(a / (a + inverse_delta_)), e);
  }
  double slope(double e) const override {
    const double a = capped(e);
    const double b = a + inverse_delta_;
    return inverse_delta_ / (2.0 * std::sqrt(a) * b * std::sqrt(b));
  }
  const RegularisingMap* regularising_map() const override { return &square_root_; }

 private:
  // e = phi(w) = w|w|, so S(phi(w)) = w / sqrt(w^2 + 1/delta): smooth, with slope 1/sqrt(1/delta) at 0.
  class SquareRoot final : public RegularisingMap {
   public:
    explicit SquareRoot(double delta) : inverse_delta_(1.0 / delta) {}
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
  double delta_, inverse_delta_;
  SquareRoot square_root_{delta_};
};
TERMINUS_REGISTER_BLOCK(Terminal, {.name = "terminal",
                                   .summary = "finite-value terminal activation of the paper, eq. (13)",
                                   .formula = "S(e) = sqrt(|e| / (|e| + 1/delta)) sgn(e); settles at t_s of eq. (18)",
                                   .derivative_rule = "dS = S'(E) .* dE, S'(e) = (1/delta) / (2 sqrt|e| (|e| + 1/delta)^1.5)",
                                   .inputs = {{"e", "any dense shape"}},
                                   .outputs = {{"y", "shape of e"}},
                                   .params = {{"delta", "0.5", "shape, in (0, 1)"}, epsilon_doc},
                                   .family = "activations"});

}  // namespace
}  // namespace terminus
