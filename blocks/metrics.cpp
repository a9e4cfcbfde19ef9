// Metrics: the error monitor, which follows an error signal's norm and measures its
// settling time beside the prediction of the design formula.
#include "blocks/activation.hpp"
#include "core/registry.hpp"

#include <cmath>
#include <limits>

namespace terminus {
namespace {

// error_monitor — y = |E|_F; at each accepted step it records when |E| last exceeded
// `tolerance`. The measured settling time is the first time after which |E| stays
// below it (interpolated between the two steps around the crossing, in log |E|).
// Given the design formula's gain, it takes the activation's output S(E) as a second input
// and asks that activation for the settling time of dE/dt = -gain S(E) from the actual E(0).
class ErrorMonitor final : public Block {
 public:
  explicit ErrorMonitor(const Params& p)
      : tolerance_(p.scalar("tolerance", 1e-6, Range::positive())), predicts_(p.has("gain")), gain_(p.scalar("gain", 1.0, Range::positive())) {
    e_ = declare_input("E");
    if (predicts_) s_ = declare_input("S", Feedthrough::none);  // never read: only its source's law is
    y_ = declare_output("y", shape_rules::fixed(Shape::scalar()));
  }
  void check_shapes(const ShapeQuery& q) const override {
    if (q[e_].sparse) throw ShapeError("the error monitor takes a dense error", {e_});
  }
  void bind_sources(const ShapeQuery& q) override {
    if (!predicts_) return;
    int order = 0;
    activation_ = dynamic_cast<const Activation*>(&q.source(s_, &order));
    if (!activation_ || order != 0)
      throw ShapeError("input S must be the output of an activation block, S(E) in dE/dt = -gain S(E)", {s_});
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
      initial_error_ = c.in(e_);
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
    namespace names = settling_statistics;
    std::vector<BlockStatistic> s{{names::tolerance, tolerance_},
                                  {"initial_norm", initial_error_.norm()},
                                  {names::initial_max_abs, initial_error_.size() ? initial_error_.cwiseAbs().maxCoeff() : 0.0},
                                  {names::measured, settled_at_}};
    if (auto predicted = predicted_settling_time(); !std::isnan(predicted)) s.push_back({names::predicted, predicted});
    return s;
  }

 private:
  double predicted_settling_time() const {
    return activation_ ? activation_->settling_time(gain_, initial_error_, tolerance_) : std::numeric_limits<double>::quiet_NaN();
  }

  double tolerance_;
  bool predicts_;
  double gain_;
  const Activation* activation_ = nullptr;
  Matrix initial_error_;
  bool started_ = false;
  double settled_at_ = std::numeric_limits<double>::quiet_NaN();
  double previous_time_ = 0, previous_norm_ = 0;
  InputPort e_, s_;
  OutputPort y_;
};
TERMINUS_REGISTER_BLOCK(ErrorMonitor, {.name = "error_monitor",
                                       .summary = "norm of an error signal, with its measured and predicted settling time",
                                       .formula = "y = |E|_F; settling time = first t after which |E| < tolerance; with gain, "
                                                  "predicted by the activation S for dE/dt = -gain S(E) (eq. (18) for terminal)",
                                       .derivative_rule = "dy = <E, dE>/|E|",
                                       .inputs = {{"E", "any dense shape"},
                                                  {"S", "with gain only: the activation's output S(E), e.g. error_monitor(E, S, gain = 5)", true}},
                                       .outputs = {{"y", "1x1"}},
                                       .params = {{"tolerance", "1e-6", "settled when |E|_F stays below this"},
                                                  {"gain", "none", "the design formula's gain (kappa, rho): predict the settling time"}},
                                       .family = "metrics"});

}  // namespace
}  // namespace terminus
