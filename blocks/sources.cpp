// Sources: the simulation clock and constants.
#include "core/operating_point.hpp"
#include "core/codegen/emitter.hpp"
#include "core/registry.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>

namespace terminus {
namespace {

// clock — t, the simulation time.
class Clock final : public Block {
 public:
  explicit Clock(const Params&) { t_ = declare_output("t", shape_rules::fixed(Shape::scalar())); }
  void output(const Context& c) override { c.out(t_)(0, 0) = c.time(); }
  void output_derivative(const Context& c, int order) override { c.dout(t_, order)(0, 0) = order == 1 ? 1.0 : 0.0; }
  int derivative_order() const override { return any_order; }
  bool emit(Emitter& g, const Emission& what) const override {
    g.line(g.out(t_, what.order) + "[0] = " + (what.order == 0 ? g.time() : what.order == 1 ? "1.0" : "0.0") + ";");
    return true;
  }
  bool depends_on_time() const override { return true; }

 private:
  OutputPort t_;
};
TERMINUS_REGISTER_BLOCK(Clock, {.name = "clock",
                                .summary = "the simulation time t",
                                .formula = "y = t",
                                .derivative_rule = "dy = 1, higher orders 0",
                                .outputs = {{"t", "1x1"}},
                                .family = "sources"});

// constant — a fixed matrix; computed once, and its derivatives are zero.
class Constant final : public Block {
 public:
  explicit Constant(const Params& p) : value_(p.matrix_with_infinities("value")) {
    y_ = declare_output("y", shape_rules::fixed(Shape::dense(value_.rows(), value_.cols())));
  }
  void output(const Context& c) override { c.out(y_) = value_; }
  void output_derivative(const Context& c, int order) override { c.dout(y_, order).setZero(); }
  int derivative_order() const override { return any_order; }
  bool emit(Emitter& g, const Emission& what) const override {
    const std::string y = g.out(y_, what.order);
    if (what.order > 0) return g.line(zero_code(y, value_.size())), true;
    g.line("{\n  static constexpr double value[] = " + literal_list(value_) + ";\n  " + copy_code(y, "value", value_.size()) + "\n}");
    return true;
  }

 private:
  Matrix value_;
  OutputPort y_;
};
TERMINUS_REGISTER_BLOCK(Constant, {.name = "constant",
                                   .summary = "a constant matrix (numbers, eye, zeros, ones fold into one)",
                                   .formula = "y = value",
                                   .derivative_rule = "dy = 0",
                                   .outputs = {{"y", "shape of value"}},
                                   .params = {{"value", "", "the matrix"}},
                                   .family = "sources"});

}  // namespace
}  // namespace terminus

namespace terminus {
namespace {

// step — before the step time `before`, from it on `after`.
class Step final : public Block {
 public:
  explicit Step(const Params& p)
      : time_(p.scalar("time", 1.0)), before_(p.matrix("before", Matrix::Zero(1, 1))), after_(p.matrix("after", Matrix::Ones(1, 1))) {
    if (before_.rows() != after_.rows() || before_.cols() != after_.cols())
      throw ParameterError("after", "parameters 'before' and 'after' must have the same shape");
    y_ = declare_output("y", shape_rules::fixed(Shape::dense(after_.rows(), after_.cols())));
  }
  void output(const Context& c) override { c.out(y_) = (held_ && chosen_ ? stepped_ : c.time() >= time_) ? after_ : before_; }
  // zero except at the jump, where the derivative does not exist
  void output_derivative(const Context& c, int order) override { c.dout(y_, order).setZero(); }
  int derivative_order() const override { return any_order; }
  bool depends_on_time() const override { return true; }
  // The jump as a zero crossing of t - time: the adaptive solvers step onto it.
  bool observes_major_steps() const override { return true; }
  void reset() override { chosen_ = located_ = false; }
  void operating_point(const Context&, StateArchive& a) override {
    a("chosen", chosen_);
    a("stepped", stepped_);
    a("located", located_);
  }
  void hold_modes(bool held) override { held_ = held; }
  void major_step(const Context& c) override {
    stepped_ = located_ || c.time() >= time_;
    chosen_ = true;
    located_ = false;
  }
  Index zero_crossing_count() const override { return 1; }
  int zero_crossing_direction(Index) const override { return 1; }
  void zero_crossings(const Context& c, double* g) const override { g[0] = c.time() - time_; }
  void zero_crossing_located(Index, int) override { located_ = true; }

 private:
  bool held_ = false, chosen_ = false, stepped_ = false, located_ = false;
  double time_;
  Matrix before_, after_;
  OutputPort y_;
};
TERMINUS_REGISTER_BLOCK(Step, {.name = "step",
                               .summary = "step from `before` to `after` at `time`",
                               .formula = "y = before for t < time, after for t >= time",
                               .derivative_rule = "dy = 0 (undefined at the jump itself, which the adaptive solvers step onto)",
                               .outputs = {{"y", "shape of before and after"}},
                               .params = {{"time", "1", "step time"}, {"before", "0", "value before"}, {"after", "1", "value after"}},
                               .family = "sources"});

// ramp — y = initial + slope * max(0, t - start).
class Ramp final : public Block {
 public:
  explicit Ramp(const Params& p) : slope_(p.scalar("slope", 1.0)), start_(p.scalar("start", 0.0)), initial_(p.scalar("initial", 0.0)) {
    y_ = declare_output("y", shape_rules::fixed(Shape::scalar()));
  }
  void output(const Context& c) override { c.out(y_)(0, 0) = initial_ + slope_ * std::max(0.0, c.time() - start_); }
  void output_derivative(const Context& c, int order) override {
    c.dout(y_, order)(0, 0) = order == 1 && c.time() > start_ ? slope_ : 0.0;
  }
  int derivative_order() const override { return any_order; }
  bool emit(Emitter& g, const Emission& what) const override {
    const std::string t = g.time(), start = literal(start_), slope = literal(slope_);
    if (what.order == 0) g.line(g.out(y_) + "[0] = " + literal(initial_) + " + " + slope + " * std::max(0.0, " + t + " - " + start + ");");
    else g.line(g.out(y_, what.order) + "[0] = " + (what.order == 1 ? t + " > " + start + " ? " + slope + " : 0.0" : std::string("0.0")) + ";");
    return true;
  }
  bool depends_on_time() const override { return true; }

 private:
  double slope_, start_, initial_;
  OutputPort y_;
};
TERMINUS_REGISTER_BLOCK(Ramp, {.name = "ramp",
                               .summary = "ramp starting at `start`",
                               .formula = "y = initial + slope * max(0, t - start)",
                               .derivative_rule = "dy = slope after start, 0 before; higher orders 0",
                               .outputs = {{"y", "1x1"}},
                               .params = {{"slope", "1", "slope"}, {"start", "0", "start time"}, {"initial", "0", "value before the start"}},
                               .family = "sources"});

// noise — smooth band-limited noise, reproducible from its seed: each element is
//   sigma * sqrt(2/N) * sum_k cos(w_k t + phi_k),
// with N components of frequencies w_k uniform in (0, bandwidth] rad/s and phases
// uniform in [0, 2 pi). Its variance is sigma^2, its spectrum flat up to the bandwidth,
// and, unlike sampled noise, it is smooth, so solvers and der() handle it exactly.
class Noise final : public Block {
 public:
  explicit Noise(const Params& p)
      : rows_(p.integer("rows", 1, 1, 100000)),
        cols_(p.integer("cols", 1, 1, 100000)),
        sigma_(p.scalar("sigma", 1.0, Range::non_negative())),
        components_(p.integer("components", 32, 1, 4096)) {
    const double bandwidth = p.scalar("bandwidth", 10.0, Range::positive());
    const auto seed = static_cast<std::uint64_t>(p.integer("seed", 1, 0, 1L << 50));
    if (static_cast<double>(rows_) * static_cast<double>(cols_) * static_cast<double>(components_) > 1e8)
      throw ParameterError("components", "noise of this size needs more than 10^8 components");
    std::mt19937_64 random(seed);
    std::uniform_real_distribution<double> frequency(0.0, bandwidth), phase(0.0, 2 * M_PI);
    const size_t n = static_cast<size_t>(rows_ * cols_ * components_);
    frequencies_.resize(n);
    phases_.resize(n);
    for (size_t i = 0; i < n; ++i) {
      frequencies_[i] = bandwidth - frequency(random);  // in (0, bandwidth]
      phases_[i] = phase(random);
    }
    amplitude_ = sigma_ * std::sqrt(2.0 / static_cast<double>(components_));
    y_ = declare_output("y", shape_rules::fixed(Shape::dense(rows_, cols_)));
  }
  void output(const Context& c) override { evaluate(c.time(), 0, c.out(y_)); }
  // d^k cos(w t + phi) = w^k cos(w t + phi + k pi/2)
  void output_derivative(const Context& c, int order) override { evaluate(c.time(), order, c.dout(y_, order)); }
  int derivative_order() const override { return any_order; }
  bool depends_on_time() const override { return true; }

 private:
  void evaluate(double t, int order, View y) const {
    const double shift = order * M_PI / 2;
    size_t k = 0;
    for (Index i = 0; i < y.size(); ++i) {
      double s = 0;
      for (long j = 0; j < components_; ++j, ++k) s += std::pow(frequencies_[k], order) * std::cos(frequencies_[k] * t + phases_[k] + shift);
      y(i) = amplitude_ * s;
    }
  }
  long rows_, cols_;
  double sigma_;
  long components_;
  double amplitude_;
  std::vector<double> frequencies_, phases_;
  OutputPort y_;
};
TERMINUS_REGISTER_BLOCK(Noise, {.name = "noise",
                                .summary = "smooth band-limited noise with a seed",
                                .formula = "y_ij = sigma sqrt(2/N) sum_k cos(w_k t + phi_k), w_k in (0, bandwidth], seeded",
                                .derivative_rule = "exact: d^k cos(w t + phi) = w^k cos(w t + phi + k pi/2)",
                                .outputs = {{"y", "rows x cols"}},
                                .params = {{"rows", "1", "rows"},
                                           {"cols", "1", "columns"},
                                           {"sigma", "1", "standard deviation"},
                                           {"bandwidth", "10", "highest angular frequency, rad/s"},
                                           {"components", "32", "cosines per element"},
                                           {"seed", "1", "random seed: the same seed gives the same noise"}},
                                .family = "sources"});

}  // namespace
}  // namespace terminus
