// Discrete blocks: updated at the sample hits of their rate (core/sample_time.hpp) and held
// between them, as Simulink's Discrete library: unit delay, zero-order hold, memory, discrete
// integrator, discrete state space and transfer function, rate transition, band-limited noise.
// Their outputs' time derivatives are 0 between hits (the compiler knows it from the rate).
#include "blocks/realisation.hpp"
#include "core/operating_point.hpp"
#include "core/registry.hpp"

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <sstream>

namespace terminus {
namespace {

// The shape of a block's output: that of `initial`, or of the input where initial is 1x1.
ShapeRule initial_or_input(const Matrix& initial, InputPort u) {
  return [rows = initial.rows(), cols = initial.cols(), u](const ShapeQuery& q) {
    if (rows * cols != 1) return Shape::dense(rows, cols);
    if (q.stalled()) return Shape::scalar();
    const Shape s = q[u];
    return Shape::dense(s.rows, s.cols);
  };
}

Matrix filled(const Matrix& initial, const Shape& shape) {
  return initial.size() == 1 ? Matrix::Constant(shape.rows, shape.cols, initial(0, 0)) : initial;
}

void check_same_size(const ShapeQuery& q, InputPort u, OutputPort y, const char* what) {
  const Shape in = q[u], out = q.output(y);
  if (in.sparse) throw ShapeError(std::string("the input of a ") + what + " must be dense", {u});
  if (!in.same_size(out)) throw ShapeError("the input does not match the " + std::string(what) + "'s state, which is " + out.str(), {u});
}

// unit_delay — z^-1: y[k] = x[k], x[k+1] = u[k], x[0] = initial.
class UnitDelay final : public Block {
 public:
  explicit UnitDelay(const Params& p) : initial_(p.matrix("initial", Matrix::Zero(1, 1))) {
    u_ = declare_input("u", Feedthrough::none);
    y_ = declare_output("y", initial_or_input(initial_, u_));
  }
  bool requires_discrete_rate() const override { return true; }
  void check_shapes(const ShapeQuery& q) const override { check_same_size(q, u_, y_, "unit delay"); }
  void prepare(const Context& c) override {
    shape_ = c.output_shape(y_);
    reset();  // an evaluation before a run's start reads the initial state
  }
  void reset() override { x_ = filled(initial_, shape_); }
  void operating_point(const Context&, StateArchive& a) override { a("x", x_); }
  void output(const Context& c) override { c.out(y_) = x_; }
  void update(const Context& c) override { x_ = c.in(u_); }

 private:
  Matrix initial_, x_;
  Shape shape_;
  InputPort u_;
  OutputPort y_;
};
TERMINUS_REGISTER_BLOCK(UnitDelay, {.name = "unit_delay",
                                    .summary = "delay by one sample period (z^-1), of a matrix signal",
                                    .formula = "y[k] = x[k], x[k+1] = u[k], x[0] = initial",
                                    .derivative_rule = "0 between sample hits",
                                    .inputs = {{"u", "any dense shape (no direct feedthrough)"}},
                                    .outputs = {{"y", "shape of initial, or of u for a 1x1 initial"}},
                                    .params = {{"initial", "0", "x[0]: a matrix, or a scalar for every element"}},
                                    .family = "discrete"});

// zero_order_hold — y[k] = u(t_k), held until the next hit. rate_transition is the same block:
// a signal of one rate read at another (Simulink's Rate Transition with deterministic transfer).
class ZeroOrderHold final : public Block {
 public:
  explicit ZeroOrderHold(const Params&) {
    u_ = declare_input("u");
    y_ = declare_output("y", shape_rules::same_as(u_));
  }
  bool requires_discrete_rate() const override { return true; }
  void check_shapes(const ShapeQuery& q) const override {
    if (q[u_].sparse) throw ShapeError("a sampled signal must be dense (full(u) makes it so)", {u_});
  }
  void output(const Context& c) override { c.out(y_) = c.in(u_); }

 private:
  InputPort u_;
  OutputPort y_;
};
TERMINUS_REGISTER_BLOCK(ZeroOrderHold, {.name = "zero_order_hold",
                                        .summary = "sample and hold: the input at each sample hit, held until the next",
                                        .formula = "y(t) = u(t_k) for t_k <= t < t_(k+1)",
                                        .derivative_rule = "0 between sample hits",
                                        .inputs = {{"u", "any dense shape"}},
                                        .outputs = {{"y", "shape of u"}},
                                        .family = "discrete"});
TERMINUS_REGISTER_BLOCK(ZeroOrderHold, {.name = "rate_transition",
                                        .summary = "a signal of one rate read at another: give sample_time, the output's rate",
                                        .formula = "y(t) = u(t_k) at the output's hits t_k (fast to slow: sampled; slow to fast: held)",
                                        .derivative_rule = "0 between sample hits",
                                        .inputs = {{"u", "any dense shape, of any rate"}},
                                        .outputs = {{"y", "shape of u"}},
                                        .family = "discrete"});

// memory — the input at the previous major step: a unit delay at a discrete rate; in a
// continuous diagram, the input at the last accepted step.
class Memory final : public Block {
 public:
  explicit Memory(const Params& p) : initial_(p.matrix("initial", Matrix::Zero(1, 1))) {
    u_ = declare_input("u", Feedthrough::none);
    y_ = declare_output("y", initial_or_input(initial_, u_));
  }
  void check_shapes(const ShapeQuery& q) const override { check_same_size(q, u_, y_, "memory"); }
  void prepare(const Context& c) override {
    shape_ = c.output_shape(y_);
    reset();
  }
  void reset() override {
    x_ = filled(initial_, shape_);
    started_ = false;
  }
  void operating_point(const Context&, StateArchive& a) override {
    a("x", x_);
    a("started", started_);
  }
  void output(const Context& c) override { c.out(y_) = x_; }
  void output_derivative(const Context& c, int order) override { c.dout(y_, order).setZero(); }
  int derivative_order() const override { return any_order; }
  void update(const Context& c) override { x_ = c.in(u_); }
  // Continuous: the first major step (the start) keeps the initial value.
  bool observes_major_steps() const override { return !sample_time().is_discrete(); }
  void major_step(const Context& c) override {
    if (started_) x_ = c.in(u_);
    started_ = true;
  }
  Dependence dependence(const Context&, PortRef, PortRef) const override { return Dependence::none; }

 private:
  Matrix initial_, x_;
  Shape shape_;
  bool started_ = false;
  InputPort u_;
  OutputPort y_;
};
TERMINUS_REGISTER_BLOCK(Memory, {.name = "memory",
                                 .summary = "the input at the previous major step (at a discrete rate: a unit delay)",
                                 .formula = "y(t_k) = u(t_(k-1)), y(t_0) = initial",
                                 .derivative_rule = "0 (held between steps)",
                                 .inputs = {{"u", "any dense shape (no direct feedthrough)"}},
                                 .outputs = {{"y", "shape of initial, or of u for a 1x1 initial"}},
                                 .params = {{"initial", "0", "the output before the first step"}},
                                 .family = "discrete"});

// discrete_integrator — Simulink's Discrete-Time Integrator with sample period T and gain K:
//   forward Euler   y[k] = x[k],               x[k+1] = x[k] + K T u[k]
//   backward Euler  y[k] = x[k] + K T u[k],    x[k+1] = y[k]
//   trapezoidal     y[k] = x[k] + K T/2 u[k],  x[k+1] = y[k] + K T/2 u[k]
// with y and x held within [lower, upper], and x reset to initial where the reset input
// (sampled at the hits) crosses zero in the direction asked.
class DiscreteIntegrator final : public Block {
 public:
  explicit DiscreteIntegrator(const Params& p)
      : initial_(p.matrix("initial", Matrix::Zero(1, 1))),
        gain_(p.scalar("gain", 1.0)),
        lower_(p.limit("lower", -std::numeric_limits<double>::infinity())),
        upper_(p.limit("upper", std::numeric_limits<double>::infinity())),
        method_(p.choice("method", "forward_euler", {"forward_euler", "backward_euler", "trapezoidal"})),
        reset_mode_(p.choice("reset", "none", {"none", "rising", "falling", "either"})) {
    if (!(lower_ < upper_)) throw ParameterError("upper", "parameter 'upper' must be greater than 'lower'");
    if (initial_.minCoeff() < lower_ || initial_.maxCoeff() > upper_)
      throw ParameterError("initial", "the initial value lies outside [lower, upper]");
    u_ = declare_input("u", method_ == "forward_euler" ? Feedthrough::none : Feedthrough::direct);
    if (reset_mode_ != "none") reset_ = declare_input("reset");
    y_ = declare_output("y", initial_or_input(initial_, u_));
  }
  bool requires_discrete_rate() const override { return true; }
  void check_shapes(const ShapeQuery& q) const override {
    check_same_size(q, u_, y_, "discrete integrator");
    if (reset_mode_ != "none" && !q[reset_].is_scalar()) throw ShapeError("the reset input must be 1x1", {reset_});
  }
  void prepare(const Context& c) override {
    shape_ = c.output_shape(y_);
    step_ = gain_ * sample_time().period() * (method_ == "trapezoidal" ? 0.5 : 1.0);
    reset();
  }
  void reset() override {
    x_ = filled(initial_, shape_);
    has_previous_ = false;
    resets_ = 0;
  }
  void operating_point(const Context&, StateArchive& a) override {
    a("x", x_);
    a("has_previous", has_previous_);
    a("previous", previous_);
    a("resets", resets_);
  }
  void output(const Context& c) override {
    if (resetting(c)) x_ = filled(initial_, shape_);
    auto y = c.out(y_);
    if (method_ == "forward_euler") y = x_;
    else y = (x_ + step_ * c.in(u_)).cwiseMax(lower_).cwiseMin(upper_);
  }
  void update(const Context& c) override {
    if (resetting(c)) ++resets_;
    if (reset_mode_ != "none") {
      previous_ = c.in(reset_)(0, 0);
      has_previous_ = true;
    }
    if (method_ == "backward_euler") x_ = c.out(y_);
    else if (method_ == "trapezoidal") x_ = (c.out(y_) + step_ * c.in(u_)).cwiseMax(lower_).cwiseMin(upper_);
    else x_ = (x_ + step_ * c.in(u_)).cwiseMax(lower_).cwiseMin(upper_);
  }
  std::vector<BlockStatistic> statistics() const override {
    if (reset_mode_ == "none") return {};
    return {{"resets", static_cast<double>(resets_)}};
  }

 private:
  // The reset input crossed zero since the last hit, in the direction asked.
  bool resetting(const Context& c) const {
    if (reset_mode_ == "none" || !has_previous_) return false;
    const double r = c.in(reset_)(0, 0);
    const bool rising = (previous_ < 0 && r >= 0) || (previous_ == 0 && r > 0);
    const bool falling = (previous_ > 0 && r <= 0) || (previous_ == 0 && r < 0);
    return reset_mode_ == "either" ? rising || falling : reset_mode_ == "rising" ? rising : falling;
  }
  Matrix initial_, x_;
  double gain_, lower_, upper_, step_ = 0;
  std::string method_, reset_mode_;
  Shape shape_;
  bool has_previous_ = false;
  double previous_ = 0;
  long resets_ = 0;
  InputPort u_, reset_;
  OutputPort y_;
};
TERMINUS_REGISTER_BLOCK(DiscreteIntegrator,
                        {.name = "discrete_integrator",
                         .summary = "discrete-time integrator (forward Euler, backward Euler, trapezoidal), with limits and reset",
                         .formula = "forward: y[k] = x[k], x[k+1] = x[k] + K T u[k]; backward: y[k] = x[k] + K T u[k], x[k+1] = y[k]; "
                                    "trapezoidal: y[k] = x[k] + K T/2 u[k], x[k+1] = y[k] + K T/2 u[k]",
                         .derivative_rule = "0 between sample hits",
                         .inputs = {{"u", "any dense shape (direct feedthrough but for forward Euler)"},
                                    {"reset", "1x1, only with reset other than \"none\"", true}},
                         .outputs = {{"y", "shape of initial, or of u for a 1x1 initial"}},
                         .params = {{"method", "\"forward_euler\"", "\"forward_euler\", \"backward_euler\" or \"trapezoidal\""},
                                    {"gain", "1", "K"},
                                    {"initial", "0", "x[0]: a matrix, or a scalar for every element"},
                                    {"lower", "-inf", "lower limit of the output and the state"},
                                    {"upper", "inf", "upper limit of the output and the state"},
                                    {"reset", "\"none\"", "reset to initial where the reset input crosses zero: \"rising\", \"falling\", \"either\""}},
                         .family = "discrete"});

// discrete_state_space — x[k+1] = A x[k] + B u[k], y[k] = C x[k] + D u[k].
class DiscreteStateSpace : public Block {
 public:
  explicit DiscreteStateSpace(const Params& p)
      : DiscreteStateSpace(Realisation{p.matrix("A"), p.matrix("B"), p.matrix("C"), p.matrix("D", Matrix())}, p) {}

 protected:
  DiscreteStateSpace(Realisation r, const Params& p) : DiscreteStateSpace(checked_linear_system(std::move(r), p)) {}
  explicit DiscreteStateSpace(LinearSystem s)
      : a_(std::move(s.a)), b_(std::move(s.b)), c_(std::move(s.c)), d_(std::move(s.d)), initial_(std::move(s.initial)), direct_(s.direct) {
    u_ = declare_input("u", direct_ ? Feedthrough::direct : Feedthrough::none);
    y_ = declare_output("y", shape_rules::fixed(Shape::dense(c_.rows(), 1)));
  }

 public:
  bool requires_discrete_rate() const override { return true; }
  void check_shapes(const ShapeQuery& q) const override {
    if (q[u_].rows != b_.cols() || q[u_].cols != 1 || q[u_].sparse)
      throw ShapeError("the input must be a " + std::to_string(b_.cols()) + "x1 vector", {u_});
  }
  void prepare(const Context&) override { reset(); }
  void reset() override { x_ = initial_; }
  void operating_point(const Context&, StateArchive& a) override { a("x", x_); }
  void output(const Context& c) override {
    c.out(y_).noalias() = c_ * x_;
    if (direct_) c.out(y_).noalias() += d_ * c.in(u_);
  }
  void update(const Context& c) override {
    next_.noalias() = a_ * x_;
    next_.noalias() += b_ * c.in(u_);
    x_.swap(next_);
  }

 private:
  Matrix a_, b_, c_, d_, initial_;
  Matrix x_, next_;
  bool direct_ = false;
  InputPort u_;
  OutputPort y_;
};
TERMINUS_REGISTER_BLOCK(DiscreteStateSpace, {.name = "discrete_state_space",
                                             .summary = "linear discrete-time state-space system",
                                             .formula = "x[k+1] = A x[k] + B u[k], y[k] = C x[k] + D u[k], x[0] = initial",
                                             .derivative_rule = "0 between sample hits",
                                             .inputs = {{"u", "m x 1 (direct feedthrough only if D is non-zero)"}},
                                             .outputs = {{"y", "p x 1"}},
                                             .params = linear_system_parameters("x[0], n x 1"),
                                             .family = "discrete"});

// discrete_transfer_fcn — H(z) = num(z)/den(z) (descending powers of z), in controllable
// canonical form.
class DiscreteTransferFunction final : public DiscreteStateSpace {
 public:
  explicit DiscreteTransferFunction(const Params& p) : DiscreteStateSpace(controllable_canonical(p.matrix("num"), p.matrix("den")), p) {}
};
TERMINUS_REGISTER_BLOCK(DiscreteTransferFunction, {.name = "discrete_transfer_fcn",
                                                   .summary = "SISO discrete transfer function",
                                                   .formula = "Y(z) = num(z)/den(z) U(z), controllable canonical realisation",
                                                   .derivative_rule = "0 between sample hits",
                                                   .inputs = {{"u", "1x1"}},
                                                   .outputs = {{"y", "1x1"}},
                                                   .params = {{"num", "", "numerator coefficients, descending powers of z"},
                                                              {"den", "", "denominator coefficients, descending powers of z"},
                                                              {"initial", "0", "initial state"}},
                                                   .family = "discrete"});

// band_limited_white_noise — Simulink's: at each hit a normal sample of variance power/T, held
// for the period T; its spectral density is then `power` up to about 1/(2T). Seeded: one seed,
// one sequence, whatever the solver.
class BandLimitedWhiteNoise final : public Block {
 public:
  explicit BandLimitedWhiteNoise(const Params& p)
      : rows_(p.integer("rows", 1, 1, 100000)),
        cols_(p.integer("cols", 1, 1, 100000)),
        power_(p.scalar("power", 0.1, Range::non_negative())),
        seed_(static_cast<std::uint64_t>(p.integer("seed", 23341, 0, 1L << 50))) {
    y_ = declare_output("y", shape_rules::fixed(Shape::dense(rows_, cols_)));
  }
  bool requires_discrete_rate() const override { return true; }
  void prepare(const Context&) override {
    scale_ = std::sqrt(power_ / sample_time().period());
    reset();
  }
  void reset() override {
    random_.seed(seed_);
    normal_.reset();
    w_.resize(rows_, cols_);
    draw();
  }
  // The generator's and the distribution's states as the standard library writes them (exact:
  // integers, and the distribution's kept sample to max_digits10).
  void operating_point(const Context&, StateArchive& a) override {
    std::ostringstream out;
    out << random_ << ' ' << normal_;
    std::string stream = out.str();
    a("random_stream", stream);
    a("w", w_);
    if (!a.restoring()) return;
    std::istringstream in(stream);
    in >> random_ >> normal_;
    if (!in) throw OperatingPointError("the state file's random stream of band_limited_white_noise cannot be read");
  }
  void output(const Context& c) override { c.out(y_) = scale_ * w_; }
  void update(const Context&) override { draw(); }

 private:
  void draw() {
    for (Index i = 0; i < w_.size(); ++i) w_(i) = normal_(random_);
  }
  Index rows_, cols_;
  double power_, scale_ = 0;
  std::uint64_t seed_;
  std::mt19937_64 random_;
  std::normal_distribution<double> normal_;
  Matrix w_;
  OutputPort y_;
};
TERMINUS_REGISTER_BLOCK(BandLimitedWhiteNoise,
                        {.name = "band_limited_white_noise",
                         .summary = "sampled white noise of a given power spectral density (Simulink's Band-Limited White Noise)",
                         .formula = "y[k] = sqrt(power/T) n[k], n[k] independent standard normal (mt19937_64 from seed), held for T",
                         .derivative_rule = "0 between sample hits",
                         .outputs = {{"y", "rows x cols"}},
                         .params = {{"power", "0.1", "noise power: the height of the power spectral density"},
                                    {"rows", "1", "rows of the output"},
                                    {"cols", "1", "columns of the output"},
                                    {"seed", "23341", "the generator's seed"}},
                         .family = "discrete"});

}  // namespace
}  // namespace terminus
