// Continuous blocks: the integrator, state space and transfer function.
#include "core/registry.hpp"

#include <cmath>
#include <limits>

namespace terminus {
namespace {

// integrator — x' = u, y = x, with x(0) = initial (a 1x1 initial fills the input's shape),
// optionally held within [lower, upper] (the state stops at a limit while u pushes outwards),
// and optionally reset to `initial` when a second input crosses zero (Simulink's external
// reset: "rising", "falling" or "either"), checked at every accepted step.
class Integrator final : public Block {
 public:
  explicit Integrator(const Params& p)
      : initial_(p.matrix("initial", Matrix::Zero(1, 1))),
        lower_(p.limit("lower", -std::numeric_limits<double>::infinity())),
        upper_(p.limit("upper", std::numeric_limits<double>::infinity())),
        reset_mode_(p.choice("reset", "none", {"none", "rising", "falling", "either"})),
        atol_(p.matrix("atol", Matrix())) {
    if (!(lower_ < upper_)) throw ParameterError("upper", "parameter 'upper' must be greater than 'lower'");
    if (atol_.size() > 0 && !(atol_.minCoeff() > 0)) throw ParameterError("atol", "parameter 'atol' must be positive");
    if (initial_.size() > 0 && (initial_.minCoeff() < lower_ || initial_.maxCoeff() > upper_))
      throw ParameterError("initial", "the initial value lies outside [lower, upper]");
    limited_ = std::isfinite(lower_) || std::isfinite(upper_);
    u_ = declare_input("u", Feedthrough::none);
    if (reset_mode_ != "none") reset_ = declare_input("reset", Feedthrough::none);
    auto shape = [this](const ShapeQuery& q) {
      if (initial_.size() != 1) return Shape::dense(initial_.rows(), initial_.cols());
      // A 1x1 initial value takes the input's shape; in a loop of such blocks, it is 1x1.
      if (q.stalled()) return Shape::scalar();
      Shape u = q[u_];
      return Shape::dense(u.rows, u.cols);
    };
    x_ = declare_state("x", shape);
    y_ = declare_output("y", shape);
  }
  void check_shapes(const ShapeQuery& q) const override {
    Shape u = q[u_];
    if (u.sparse) throw ShapeError("an integrator's input must be dense", {u_});
    Shape y = q.output(y_);
    if (!u.same_size(y)) throw ShapeError("the input does not match the integrator's state, which is " + y.str(), {u_});
    if (reset_mode_ != "none" && !q[reset_].is_scalar()) throw ShapeError("the reset input must be 1x1", {reset_});
    if (atol_.size() > 1 && (atol_.rows() != y.rows || atol_.cols() != y.cols))
      throw ShapeError("parameter 'atol' is " + Shape::dense(atol_.rows(), atol_.cols()).str() + "; it must be a scalar or " + y.str() +
                           ", the integrator's state");
  }
  bool absolute_tolerance(const Context& c) override {
    if (atol_.size() == 0) return false;
    auto atol = c.state_tolerance(x_);
    if (atol_.size() == 1) atol.setConstant(atol_(0, 0)); else atol = atol_;
    return true;
  }
  bool observes_major_steps() const override { return reset_mode_ != "none"; }
  void reset() override { has_previous_ = pending_ = false; }
  void major_step(const Context& c) override {
    const double r = c.in(reset_)(0, 0);
    if (has_previous_) {
      const bool rising = (previous_ < 0 && r >= 0) || (previous_ == 0 && r > 0);
      const bool falling = (previous_ > 0 && r <= 0) || (previous_ == 0 && r < 0);
      pending_ = pending_ || (reset_mode_ == "rising" && rising) || (reset_mode_ == "falling" && falling) ||
                 (reset_mode_ == "either" && (rising || falling));
    }
    previous_ = r;
    has_previous_ = true;
  }
  bool reset_states(const Context& c) override {
    if (!pending_) return false;
    pending_ = false;
    auto x = c.reset_state(x_);
    if (initial_.size() == 1) x.setConstant(initial_(0, 0)); else x = initial_;
    ++resets_;
    return true;
  }
  std::vector<BlockStatistic> statistics() const override {
    if (reset_mode_ == "none") return {};
    return {{"resets", static_cast<double>(resets_)}};
  }
  void initial_state(const Context& c) override {
    auto x0 = c.initial_state(x_);
    if (initial_.size() == 1) x0.setConstant(initial_(0, 0)); else x0 = initial_;
  }
  void output(const Context& c) override {
    if (limited_) c.out(y_) = c.state(x_).cwiseMax(lower_).cwiseMin(upper_);
    else c.out(y_) = c.state(x_);
  }
  void state_derivative(const Context& c) override { rate(c, c.in(u_), c.dstate(x_)); }
  // d^k y = d^(k-1) u (zero where a limit holds the state)
  void output_derivative(const Context& c, int order) override {
    if (!limited_) {
      c.dout(y_, order) = c.din(u_, order - 1);
      return;
    }
    Matrix& d = c.dout(y_, order);
    rate(c, c.din(u_, order - 1), d);
    if (order > 1)
      for (Index i = 0; i < d.size(); ++i)
        if (held(c.state(x_)(i), c.in(u_)(i))) d(i) = 0;
  }
  int derivative_order() const override { return any_order; }
  // y on x and dx/dt on u, element by element; nothing on the reset input or on x itself.
  Dependence dependence(const Context&, PortRef of, PortRef on) const override {
    if (of.kind == PortRef::Kind::output) return on.kind == PortRef::Kind::state ? Dependence::elementwise : Dependence::none;
    return on == PortRef::input(u_) ? Dependence::elementwise : Dependence::none;
  }
  // Along a direction v of the state: dy = v and dx' = du, both zero where a limit holds.
  bool has_tangent_rule() const override { return true; }
  void output_tangent(const Context& value, const Context& tangent) override {
    Matrix& y = tangent.out(y_);
    y = tangent.state(x_);
    if (!limited_) return;
    auto x = value.state(x_);
    for (Index i = 0; i < y.size(); ++i)
      if (!(x(i) > lower_ && x(i) < upper_)) y(i) = 0;
  }
  void state_derivative_tangent(const Context& value, const Context& tangent) override {
    auto d = tangent.dstate(x_);
    d = tangent.in(u_);
    if (!limited_) return;
    auto x = value.state(x_);
    const Matrix& u = value.in(u_);
    for (Index i = 0; i < d.size(); ++i)
      if (held(x(i), u(i))) d(i) = 0;
  }

 private:
  bool held(double x, double u) const { return (x >= upper_ && u > 0) || (x <= lower_ && u < 0); }
  template <class Out>
  void rate(const Context& c, const Matrix& u, Out&& out) const {
    if (!limited_) {
      out = u;
      return;
    }
    auto x = c.state(x_);
    const Matrix& pushing = c.in(u_);
    for (Index i = 0; i < u.size(); ++i) out(i) = held(x(i), pushing(i)) ? 0.0 : u(i);
  }
  Matrix initial_;
  double lower_, upper_;
  std::string reset_mode_;
  Matrix atol_;  // empty: the run's
  bool limited_ = false;
  bool has_previous_ = false, pending_ = false;
  double previous_ = 0;
  long resets_ = 0;
  InputPort u_, reset_;
  StatePort x_;
  OutputPort y_;
};
TERMINUS_REGISTER_BLOCK(Integrator, {.name = "integrator",
                                     .summary = "continuous integrator of a matrix signal",
                                     .formula = "dx/dt = u, y = x, x(0) = initial; optionally held within [lower, upper]",
                                     .derivative_rule = "dy = u (the input itself); d^k y = d^(k-1) u",
                                     .inputs = {{"u", "any dense shape (no direct feedthrough)"},
                                                {"reset", "1x1, only with reset other than \"none\"", true}},
                                     .outputs = {{"y", "shape of initial, or of u for a 1x1 initial"}},
                                     .params = {{"initial", "0", "x(0): a matrix, or a scalar for every element"},
                                                {"lower", "-inf", "lower limit of the state"},
                                                {"upper", "inf", "upper limit of the state"},
                                                {"reset", "\"none\"", "reset to initial when the reset input crosses zero: \"rising\", \"falling\", \"either\""},
                                                {"atol", "the run's atol", "absolute tolerance of this state for the adaptive solvers: a scalar, or a matrix of its shape (Simulink's per-block absolute tolerance)"}},
                                     .family = "continuous"});

// state_space — x' = A x + B u, y = C x + D u. u feeds through only if D is non-zero.
class StateSpace : public Block {
 public:
  explicit StateSpace(const Params& p)
      : StateSpace(p.matrix("A"), p.matrix("B"), p.matrix("C"), p.matrix("D", Matrix()), p) {}

 protected:
  StateSpace(Matrix a, Matrix b, Matrix c, Matrix d, const Params& p) : a_(std::move(a)), b_(std::move(b)), c_(std::move(c)), d_(std::move(d)) {
    const Index n = a_.rows();
    if (a_.cols() != n) throw ParameterError("A", "parameter 'A' must be square");
    if (b_.rows() != n) throw ParameterError("B", "parameter 'B' must have as many rows as A");
    if (c_.cols() != n) throw ParameterError("C", "parameter 'C' must have as many columns as A");
    if (d_.size() == 0) d_ = Matrix::Zero(c_.rows(), b_.cols());
    if (d_.rows() != c_.rows() || d_.cols() != b_.cols()) throw ParameterError("D", "parameter 'D' must be (rows of C) x (columns of B)");
    initial_ = p.matrix("initial", Matrix::Zero(n, 1));
    if (initial_.size() == 1 && n != 1) initial_ = Matrix::Constant(n, 1, initial_(0, 0));
    if (initial_.rows() != n || initial_.cols() != 1) throw ParameterError("initial", "parameter 'initial' must be a vector of the state's size");
    direct_ = !d_.isZero(0.0);
    u_ = declare_input("u", direct_ ? Feedthrough::direct : Feedthrough::none);
    x_ = declare_state("x", shape_rules::fixed(Shape::dense(n, 1)));
    y_ = declare_output("y", shape_rules::fixed(Shape::dense(c_.rows(), 1)));
  }

 public:
  void check_shapes(const ShapeQuery& q) const override {
    if (q[u_].rows != b_.cols() || q[u_].cols != 1 || q[u_].sparse)
      throw ShapeError("the input must be a " + std::to_string(b_.cols()) + "x1 vector", {u_});
  }
  void prepare(const Context&) override { work_.assign(2, Vector::Zero(a_.rows())); }
  void initial_state(const Context& c) override { c.initial_state(x_) = initial_; }
  void output(const Context& c) override {
    c.out(y_).noalias() = c_ * c.state(x_);
    if (direct_) c.out(y_).noalias() += d_ * c.in(u_);
  }
  void state_derivative(const Context& c) override {
    c.dstate(x_).noalias() = a_ * c.state(x_);
    c.dstate(x_).noalias() += b_ * c.in(u_);
  }
  // x^(k) = A x^(k-1) + B u^(k-1), y^(k) = C x^(k) + D u^(k)
  void output_derivative(const Context& c, int order) override {
    Vector& x = work_[0];
    Vector& next = work_[1];
    x = c.state(x_);
    for (int k = 1; k <= order; ++k) {
      next.noalias() = a_ * x;
      if (!(k - 1 > 0 && c.din_is_zero(u_, k - 1))) next.noalias() += b_ * c.din(u_, k - 1);
      x.swap(next);
    }
    c.dout(y_, order).noalias() = c_ * x;
    if (direct_ && !c.din_is_zero(u_, order)) c.dout(y_, order).noalias() += d_ * c.din(u_, order);
  }
  int derivative_order() const override { return any_order; }
  // Linear in (x, u): the tangent rules are the block's own equations.
  bool has_tangent_rule() const override { return true; }
  void output_tangent(const Context&, const Context& tangent) override { output(tangent); }
  void state_derivative_tangent(const Context&, const Context& tangent) override { state_derivative(tangent); }

 private:
  Matrix a_, b_, c_, d_, initial_;
  bool direct_ = false;
  std::vector<Vector> work_;
  InputPort u_;
  StatePort x_;
  OutputPort y_;
};
TERMINUS_REGISTER_BLOCK(StateSpace, {.name = "state_space",
                                     .summary = "linear state-space system",
                                     .formula = "dx/dt = A x + B u, y = C x + D u, x(0) = initial",
                                     .derivative_rule = "x^(k) = A x^(k-1) + B u^(k-1); y^(k) = C x^(k) + D u^(k)",
                                     .inputs = {{"u", "m x 1 (direct feedthrough only if D is non-zero)"}},
                                     .outputs = {{"y", "p x 1"}},
                                     .params = {{"A", "", "n x n"},
                                                {"B", "", "n x m"},
                                                {"C", "", "p x n"},
                                                {"D", "0", "p x m"},
                                                {"initial", "0", "x(0), n x 1"}},
                                     .family = "continuous"});

// transfer_fcn — H(s) = num(s)/den(s) (coefficients by descending powers), realised in
// controllable canonical form.
class TransferFunction final : public StateSpace {
 public:
  explicit TransferFunction(const Params& p) : TransferFunction(realise(p.matrix("num"), p.matrix("den")), p) {}

 private:
  struct Realisation {
    Matrix a, b, c, d;
  };
  TransferFunction(Realisation r, const Params& p) : StateSpace(std::move(r.a), std::move(r.b), std::move(r.c), std::move(r.d), p) {}
  static Realisation realise(const Matrix& num_in, const Matrix& den_in) {
    Vector num = num_in.reshaped(), den = den_in.reshaped();
    Index lead = 0;
    while (lead < den.size() && den(lead) == 0) ++lead;
    if (lead == den.size()) throw ParameterError("den", "parameter 'den' must not be all zero");
    den = den.segment(lead, den.size() - lead).eval();
    const Index n = den.size() - 1;
    if (num.size() > den.size()) throw ParameterError("num", "the transfer function must be proper: num no longer than den");
    if (n == 0) throw ParameterError("den", "den must have degree at least 1 (use gain for a constant)");
    Vector b = Vector::Zero(n + 1);
    b.tail(num.size()) = num;
    b /= den(0);
    Vector a = den / den(0);
    Realisation r;
    r.a = Matrix::Zero(n, n);
    for (Index i = 0; i + 1 < n; ++i) r.a(i, i + 1) = 1;
    for (Index j = 0; j < n; ++j) r.a(n - 1, j) = -a(n - j);
    r.b = Matrix::Zero(n, 1);
    r.b(n - 1, 0) = 1;
    r.c = Matrix(1, n);
    for (Index j = 0; j < n; ++j) r.c(0, j) = b(n - j) - a(n - j) * b(0);
    r.d = Matrix::Constant(1, 1, b(0));
    return r;
  }
};
TERMINUS_REGISTER_BLOCK(TransferFunction, {.name = "transfer_fcn",
                                           .summary = "SISO transfer function",
                                           .formula = "Y(s) = num(s)/den(s) U(s), controllable canonical realisation",
                                           .derivative_rule = "through the state-space realisation",
                                           .inputs = {{"u", "1x1"}},
                                           .outputs = {{"y", "1x1"}},
                                           .params = {{"num", "", "numerator coefficients, descending powers"},
                                                      {"den", "", "denominator coefficients, descending powers"},
                                                      {"initial", "0", "initial state"}},
                                           .family = "continuous"});

}  // namespace
}  // namespace terminus
