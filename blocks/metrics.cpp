// Metrics: the error monitor, which follows an error signal's norm and measures its
// settling time beside the prediction of the design formula.
#include "blocks/settling_time.hpp"
#include "core/registry.hpp"

#include <cmath>
#include <limits>

namespace terminus {
namespace {

// error_monitor — y = |E|_F; at each accepted step it records when |E| last exceeded
// `tolerance`. The measured settling time is the first time after which |E| stays
// below it (interpolated between the two steps around the crossing, in log |E|).
// With gain and activation given, it also predicts the settling time of
// dE/dt = -gain S(E) from the largest |e_ij(0)| (eq. (18) for the terminal activation).
class ErrorMonitor final : public Block {
 public:
  explicit ErrorMonitor(const Params& p)
      : tolerance_(p.scalar("tolerance", 1e-6, Range::positive())),
        activation_(p.choice("activation", "", {"", "terminal", "power_activation", "sign_bi_power", "linear"})),
        gain_(p.scalar("gain", 1.0, Range::positive())),
        delta_(p.scalar("delta", 0.5, Range::open(0.0, 1.0))),
        exponent_(p.scalar("p", 0.5, Range::positive())),
        r_(p.scalar("r", 0.5, Range::open(0.0, 1.0))) {
    e_ = declare_input("E");
    y_ = declare_output("y", shape_rules::fixed(Shape::scalar()));
  }
  void check_shapes(const ShapeQuery& q) const override {
    if (q[e_].sparse) throw ShapeError("the error monitor takes a dense error", {e_});
  }
  void output(const Context& c) override { c.out(y_)(0, 0) = c.in(e_).norm(); }
  // d|E|/dt = <E, dE> / |E|
  void output_derivative(const Context& c, int) override {
    const Matrix& e = c.in(e_);
    const double n = e.norm();
    c.dout(y_, 1)(0, 0) = n > 0 ? e.cwiseProduct(c.din(e_, 1)).sum() / n : 0.0;
  }
  int derivative_order() const override { return 1; }

  bool observes_major_steps() const override { return true; }
  void reset() override {
    started_ = false;
    settled_at_ = std::numeric_limits<double>::quiet_NaN();
  }
  void major_step(const Context& c) override {
    const double t = c.time();
    const double norm = c.out(y_)(0, 0);
    if (!started_) {
      started_ = true;
      initial_norm_ = norm;
      initial_max_ = c.in(e_).size() ? c.in(e_).cwiseAbs().maxCoeff() : 0.0;
      settled_at_ = norm < tolerance_ ? t : std::numeric_limits<double>::quiet_NaN();
    } else if (norm >= tolerance_ || !std::isfinite(norm)) {
      settled_at_ = std::numeric_limits<double>::quiet_NaN();
    } else if (std::isnan(settled_at_)) {
      // first step below after one above: place the crossing between them
      if (previous_norm_ > tolerance_ && norm > 0) {
        const double s = std::log(previous_norm_ / tolerance_) / std::log(previous_norm_ / norm);
        settled_at_ = previous_time_ + s * (t - previous_time_);
      } else {
        settled_at_ = t;
      }
    }
    previous_time_ = t;
    previous_norm_ = norm;
  }
  std::vector<BlockStatistic> statistics() const override {
    std::vector<BlockStatistic> s{{"tolerance", tolerance_},
                                  {"initial_norm", initial_norm_},
                                  {"initial_max_abs", initial_max_},
                                  {"measured_settling_time", settled_at_}};
    if (auto predicted = predicted_settling_time(); !std::isnan(predicted)) s.push_back({"predicted_settling_time", predicted});
    return s;
  }

 private:
  double predicted_settling_time() const {
    if (activation_ == "terminal") return terminal_settling_time(gain_, delta_, initial_max_);
    if (activation_ == "power_activation") return power_settling_time(gain_, exponent_, initial_max_);
    if (activation_ == "sign_bi_power") return sign_bi_power_settling_bound(gain_, r_, initial_max_);
    if (activation_ == "linear" && initial_max_ > 0) {
      // E(t) = E(0) exp(-gain t): the norm reaches the tolerance at log(|E(0)|/tol)/gain
      return initial_norm_ > tolerance_ ? std::log(initial_norm_ / tolerance_) / gain_ : 0.0;
    }
    return std::numeric_limits<double>::quiet_NaN();
  }

  double tolerance_;
  std::string activation_;
  double gain_, delta_, exponent_, r_;
  bool started_ = false;
  double initial_norm_ = 0, initial_max_ = 0;
  double settled_at_ = std::numeric_limits<double>::quiet_NaN();
  double previous_time_ = 0, previous_norm_ = 0;
  InputPort e_;
  OutputPort y_;
};
TERMINUS_REGISTER_BLOCK(ErrorMonitor, {.name = "error_monitor",
                                       .summary = "norm of an error signal, with its measured and predicted settling time",
                                       .formula = "y = |E|_F; settling time = first t after which |E| < tolerance; "
                                                  "predicted for dE/dt = -gain S(E) (eq. (18) for terminal)",
                                       .derivative_rule = "dy = <E, dE>/|E|",
                                       .inputs = {{"E", "any dense shape"}},
                                       .outputs = {{"y", "1x1"}},
                                       .params = {{"tolerance", "1e-6", "settled when |E|_F stays below this"},
                                                  {"activation", "\"\"", "\"terminal\", \"power_activation\", \"sign_bi_power\" or \"linear\": predict"},
                                                  {"gain", "1", "the design formula's gain (kappa, rho)"},
                                                  {"delta", "0.5", "terminal: delta"},
                                                  {"p", "0.5", "power_activation: exponent in (0, 1)"},
                                                  {"r", "0.5", "sign_bi_power: r"}},
                                       .family = "metrics"});

}  // namespace
}  // namespace terminus
