// Metrics: the error monitor, which follows an error signal's norm and measures its settling
// time beside the prediction of the design formula; and each element's settling time.
#include "blocks/activation.hpp"
#include "kernels/norms.hpp"
#include "blocks/settling_time.hpp"
#include "core/codegen/emitter.hpp"
#include "core/operating_point.hpp"
#include "core/registry.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace terminus {
namespace {

constexpr double not_a_time = std::numeric_limits<double>::quiet_NaN();

// error_monitor — y = |E| (Frobenius, or the largest |e_ij|); at each accepted step it
// records when |E| last fell below `tolerance`. The measured settling time is the first time
// after which |E| stays below it, if it then stays there for the rest of the run and at
// least settling_statistics::settled_for_at_least of it. Given the design formula's gain, it takes the
// activation's output S(E) as a second input and predicts the settling time of
// dE/dt = -gain S(E) from the actual E(0) by quadrature of S (blocks/settling_time.hpp).
class ErrorMonitor final : public Block {
 public:
  explicit ErrorMonitor(const Params& p)
      : tolerance_(p.scalar("tolerance", 1e-6, Range::positive())),
        predicts_(p.has("gain")),
        gain_(p.scalar("gain", 1.0, Range::positive())),
        largest_element_(p.choice("norm", "fro", {"fro", "max"}) == "max") {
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
  void output(const Context& c) override { c.out(y_)(0, 0) = norm(c.in(e_)); }
  // d|E|_F/dt = <E, dE> / |E|_F; d max|e|/dt = sgn(e_k) de_k at the largest |e_k|.
  void output_derivative(const Context& c, int) override {
    const auto e = c.in(e_);
    const auto de = c.din(e_, 1);
    double& y = c.dout(y_, 1)(0, 0);
    if (largest_element_) {
      Index k = 0;
      y = kernels::largest_abs(e.data(), e.size(), &k) > 0 ? (e(k) > 0 ? de(k) : -de(k)) : 0.0;
    } else {
      const double n = kernels::frobenius_norm(e.data(), e.size());
      y = n > 0 ? kernels::dot(e.data(), de.data(), e.size()) / n : 0.0;
    }
  }
  int derivative_order() const override { return 1; }
  // |E| and its derivative; what it records at major steps is the run summary's, not the model's.
  bool emit(Emitter& g, const Emission& what) const override {
    g.include("kernels/norms.hpp");
    const std::string e = g.in(e_), n = std::to_string(g.input_shape(e_).size()), k = kernel_prefix;
    if (what.order == 0) {
      g.line(g.out(y_) + "[0] = " + (largest_element_ ? k + "largest_abs(" : k + "frobenius_norm(") + e + ", " + n + ");");
    } else if (largest_element_) {
      g.line("{\n  long k = 0;\n  " + g.out(y_, 1) + "[0] = " + k + "largest_abs(" + e + ", " + n + ", &k) > 0 ? (" + e + "[k] > 0 ? " + g.in(e_, 1) +
             "[k] : -" + g.in(e_, 1) + "[k]) : 0.0;\n}");
    } else {
      g.line("{\n  const double n = " + k + "frobenius_norm(" + e + ", " + n + ");\n  " + g.out(y_, 1) + "[0] = n > 0 ? " + k + "dot(" + e + ", " +
             g.in(e_, 1) + ", " + n + ") / n : 0.0;\n}");
    }
    return true;
  }

  bool observes_major_steps() const override { return true; }
  void reset() override {
    clock_.reset();
    started_ = false;
  }
  void operating_point(const Context&, StateArchive& a) override {
    a("started", started_);
    a("start", start_);
    a("last", last_);
    a("initial_error", initial_error_);
    std::array<double, 4> clock = clock_.saved();
    std::vector<double> saved(clock.begin(), clock.end());
    a("clock", saved);
    if (!a.restoring()) return;
    if (saved.size() != 4) throw OperatingPointError("the state file's settling clock is not one");
    std::copy(saved.begin(), saved.end(), clock.begin());
    clock_.restore(clock);
  }
  void major_step(const Context& c) override {
    if (!started_) {
      started_ = true;
      start_ = c.time();
      initial_error_ = c.in(e_);
    }
    last_ = c.time();
    const double value = c.out(y_)(0, 0);
    clock_.update(last_, std::isfinite(value) ? value : std::numeric_limits<double>::infinity(), tolerance_);
  }
  std::vector<BlockStatistic> statistics() const override {
    namespace names = settling_statistics;
    const double since = clock_.since();
    const bool stayed = !std::isnan(since) && last_ - since >= names::settled_for_at_least * (last_ - start_);
    std::vector<BlockStatistic> s{{names::tolerance, tolerance_},
                                  {"initial_norm", initial_error_.norm()},
                                  {names::initial_max_abs, largest(initial_error_)},
                                  {names::measured, stayed ? since : not_a_time}};
    if (!std::isnan(since) && !stayed) s.push_back({names::below_since, since});
    if (activation_) {
      auto law = [this](double e) { return activation_->law(e); };
      s.push_back({names::predicted, predicted_settling_time()});
      if (double zero = descent_time(law, gain_, largest(initial_error_), 0.0); std::isfinite(zero)) s.push_back({names::time_to_zero, zero});
    }
    return s;
  }

 private:
  static double largest(ConstView e) { return e.size() ? e.cwiseAbs().maxCoeff() : 0.0; }
  double norm(ConstView e) const {
    return largest_element_ ? kernels::largest_abs(e.data(), e.size()) : kernels::frobenius_norm(e.data(), e.size());
  }
  // Each element obeys de/dt = -gain S(e) alone, and the slowest starts largest: in the largest
  // element's norm that one decides, exactly. In the Frobenius norm, a homogeneous S (S(e) = e)
  // scales to |E| itself; for any other S, |E|_F < tol once every element is below tol/sqrt(m)
  // (m elements not 0 at the start): exact when they start at one magnitude (E(0) = -I), an
  // upper bound otherwise.
  double predicted_settling_time() const {
    auto law = [this](double e) { return activation_->law(e); };
    const double top = largest(initial_error_);
    if (largest_element_) return descent_time(law, gain_, top, tolerance_);
    if (activation_->homogeneous()) return descent_time(law, gain_, initial_error_.norm(), tolerance_);
    const double nonzero = static_cast<double>((initial_error_.array() != 0).count());
    return descent_time(law, gain_, top, tolerance_ / std::sqrt(std::max(nonzero, 1.0)));
  }

  double tolerance_;
  bool predicts_;
  double gain_;
  bool largest_element_;
  const Activation* activation_ = nullptr;
  Matrix initial_error_;
  SettlingClock clock_;
  bool started_ = false;
  double start_ = 0, last_ = 0;
  InputPort e_, s_;
  OutputPort y_;
};
TERMINUS_REGISTER_BLOCK(ErrorMonitor, {.name = "error_monitor",
                                       .summary = "norm of an error signal, with its measured and predicted settling time",
                                       .formula = "y = |E|_F (or max |e_ij|); settling time = first t after which |E| < tolerance for the rest "
                                                  "of the run (and at least " +
                                                  std::to_string(static_cast<int>(100 * settling_statistics::settled_for_at_least)) +
                                                  "% of it); with gain, predicted for dE/dt = -gain S(E) "
                                                  "by quadrature of the activation S (eq. (18) for terminal)",
                                       .derivative_rule = "dy = <E, dE>/|E|_F; for norm = \"max\", sgn(E_k) dE_k at the largest |E_k|",
                                       .inputs = {{"E", "any dense shape"},
                                                  {"S", "with gain only: the activation's output S(E), e.g. error_monitor(E, S, gain = 5)", true}},
                                       .outputs = {{"y", "1x1"}},
                                       .params = {{"tolerance", "1e-6", "settled when |E| stays below this"},
                                                  {"gain", "none", "the design formula's gain (kappa, rho): predict the settling time"},
                                                  {"norm", "\"fro\"", "|E|: \"fro\" (Frobenius) or \"max\" (largest |e_ij|, as eq. (18) is per element)"}},
                                       .family = "metrics"});

// settling_times — y_ij = the time since which |e_ij| has stayed below `tolerance`, NaN while it
// is not: each element's settling time, placed between accepted steps as the monitor does.
class ElementSettling final : public Block {
 public:
  explicit ElementSettling(const Params& p) : tolerance_(p.scalar("tolerance", 1e-6, Range::positive())) {
    e_ = declare_input("E");
    y_ = declare_output("y", shape_rules::dense_like(e_));
  }
  void check_shapes(const ShapeQuery& q) const override {
    if (q[e_].sparse) throw ShapeError("settling_times takes a dense error", {e_});
  }
  void prepare(const Context& c) override { clocks_.assign(static_cast<size_t>(c.input_shape(e_).size()), SettlingClock{}); }
  // As of the last accepted step and the point being evaluated.
  void output(const Context& c) override {
    const auto e = c.in(e_);
    auto y = c.out(y_);
    for (Index i = 0; i < e.size(); ++i) y(i) = clocks_[static_cast<size_t>(i)].peek(c.time(), std::abs(e(i)), tolerance_);
  }
  bool observes_major_steps() const override { return true; }
  void reset() override {
    for (auto& clock : clocks_) clock.reset();
  }
  void operating_point(const Context&, StateArchive& a) override {
    std::vector<double> saved;
    for (const auto& clock : clocks_) {
      const auto s = clock.saved();
      saved.insert(saved.end(), s.begin(), s.end());
    }
    a("clocks", saved);
    if (!a.restoring()) return;
    if (saved.size() != 4 * clocks_.size()) throw OperatingPointError("the state file holds another number of settling clocks");
    for (size_t i = 0; i < clocks_.size(); ++i) clocks_[i].restore({saved[4 * i], saved[4 * i + 1], saved[4 * i + 2], saved[4 * i + 3]});
  }
  void major_step(const Context& c) override {
    const auto e = c.in(e_);
    for (Index i = 0; i < e.size(); ++i) clocks_[static_cast<size_t>(i)].update(c.time(), std::abs(e(i)), tolerance_);
  }

 private:
  double tolerance_;
  std::vector<SettlingClock> clocks_;
  InputPort e_;
  OutputPort y_;
};
TERMINUS_REGISTER_BLOCK(ElementSettling, {.name = "settling_times",
                                          .summary = "each element's settling time: since when |e_ij| has stayed below a tolerance",
                                          .formula = "y_ij = first t after which |e_ij| < tolerance, NaN while |e_ij| is not (eq. (18) is per element)",
                                          .derivative_rule = "none",
                                          .inputs = {{"E", "any dense shape"}},
                                          .outputs = {{"y", "shape of E"}},
                                          .params = {{"tolerance", "1e-6", "settled when |e_ij| stays below this"}},
                                          .family = "metrics"});

}  // namespace
}  // namespace terminus
