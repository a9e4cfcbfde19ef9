// Continuous blocks: the integrator, state space and transfer function.
#include "blocks/located_switches.hpp"
#include "blocks/realisation.hpp"
#include "core/codegen/emitter.hpp"
#include "core/registry.hpp"

#include <algorithm>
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
        external_(p.choice("initial_source", "internal", {"internal", "external"}) == "external"),
        atol_(p.matrix("atol", Matrix())) {
    if (!(lower_ < upper_)) throw ParameterError("upper", "parameter 'upper' must be greater than 'lower'");
    if (atol_.size() > 0 && !(atol_.minCoeff() > 0)) throw ParameterError("atol", "parameter 'atol' must be positive");
    if (initial_.size() > 0 && (initial_.minCoeff() < lower_ || initial_.maxCoeff() > upper_))
      throw ParameterError("initial", "the initial value lies outside [lower, upper]");
    limited_ = std::isfinite(lower_) || std::isfinite(upper_);
    u_ = declare_input("u", Feedthrough::none);
    if (reset_mode_ != "none") reset_ = declare_input("reset", Feedthrough::none);
    if (external_ && reset_mode_ == "none") throw ParameterError("initial_source", "an external initial value is read at resets: give reset");
    if (external_) reset_value_ = declare_input("x0", Feedthrough::none);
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
    if (external_ && !q[reset_value_].same_size(y)) throw ShapeError("the reset value x0 must be " + y.str() + ", the integrator's state", {reset_value_});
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
  bool observes_major_steps() const override { return reset_mode_ != "none" || limited_; }
  void reset() override {
    has_previous_ = pending_ = false;
    modes_chosen_ = false;
    located_.clear();
  }
  void operating_point(const Context&, StateArchive& a) override {
    a("has_previous", has_previous_);
    a("pending", pending_);
    a("previous", previous_);
    a("resets", resets_);
    a("modes_chosen", modes_chosen_);
    a("modes", modes_);
    located_.operating_point(a);
  }
  void prepare(const Context& c) override {
    size_ = c.output_shape(y_).size();
    if (limited_) modes_.assign(static_cast<size_t>(size_), 0);
  }
  void major_step(const Context& c) override {
    if (limited_) {  // each element's limit mode from the point, or as a located crossing decided
      auto x = c.state(x_);
      const auto u = c.in(u_);
      for (Index i = 0; i < size_; ++i) modes_[static_cast<size_t>(i)] = live_mode(x(i), u(i));
      located_.apply(c.time(), [&](Index i, int mode) { modes_[static_cast<size_t>(i)] = mode; });
      modes_chosen_ = true;
    }
    if (reset_mode_ == "none") return;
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
    if (external_) x = c.in(reset_value_);
    else if (initial_.size() == 1) x.setConstant(initial_(0, 0));
    else x = initial_;
    ++resets_;
    return true;
  }
  std::vector<BlockStatistic> statistics() const override {
    if (reset_mode_ == "none") return {};
    return {{"resets", static_cast<double>(resets_)}};
  }
  // Zero crossings: the reset input's (the reset happens at its located time); and, with limits,
  // per element the state reaching upper (rising) or lower (falling) while free, and the input
  // turning back (falling u at upper, falling -u at lower) while held.
  Index zero_crossing_count() const override { return (reset_mode_ == "none" ? 0 : 1) + (limited_ ? 3 * size_ : 0); }
  int zero_crossing_direction(Index i) const override {
    if (reset_mode_ != "none" && i == 0) return reset_mode_ == "rising" ? 1 : reset_mode_ == "falling" ? -1 : 0;
    return limit_function(i) < size_ ? 1 : -1;
  }
  void zero_crossings(const Context& c, double* g) const override {
    if (reset_mode_ != "none") *g++ = c.in(reset_)(0, 0);
    if (!limited_) return;
    auto x = c.state(x_);
    const auto u = c.in(u_);
    for (Index i = 0; i < size_; ++i) {
      const int mode = mode_of(x(i), u(i), i);
      g[i] = mode == 0 ? x(i) - upper_ : -1.0;
      g[size_ + i] = mode == 0 ? x(i) - lower_ : 1.0;
      g[2 * size_ + i] = mode > 0 ? u(i) : mode < 0 ? -u(i) : 1.0;
    }
  }
  void zero_crossing_located(Index i, int) override {
    if (reset_mode_ != "none" && i == 0) {
      pending_ = true;
      return;
    }
    const Index f = limit_function(i), element = f % size_;
    located_.decide(element, f < size_ ? 1 : f < 2 * size_ ? -1 : 0);  // at upper, at lower, free again
  }
  void hold_modes(bool held) override { hold_ = held; }
  void initial_state(const Context& c) override {
    auto x0 = c.initial_state(x_);
    if (initial_.size() == 1) x0.setConstant(initial_(0, 0)); else x0 = initial_;
  }
  bool integrates(Integration& ports) const override {
    ports = {u_, x_, y_};
    return !limited_;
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
    auto d = c.dout(y_, order);
    rate(c, c.din(u_, order - 1), d);
    if (order > 1)
      for (Index i = 0; i < d.size(); ++i)
        if (mode_of(c.state(x_)(i), c.in(u_)(i), i) != 0) d(i) = 0;
  }
  int derivative_order() const override { return any_order; }
  // Without limits or resets: y = x, d^k y = d^(k-1) u, dx/dt = u, x(0) = initial.
  bool emit(Emitter& g, const Emission& what) const override {
    if (limited_ || reset_mode_ != "none") return false;
    const Index n = g.state_shape(x_).size();
    switch (what.kind) {
      case Emission::Kind::initial_state:
        if (initial_.size() == 1) g.line("std::fill(" + g.initial_state(x_) + ", " + g.initial_state(x_) + " + " + std::to_string(n) + ", " + literal(initial_(0, 0)) + ");");
        else g.line("{\n  static constexpr double initial[] = " + literal_list(initial_) + ";\n  " + copy_code(g.initial_state(x_), "initial", n) + "\n}");
        return true;
      case Emission::Kind::state_derivative: return g.line(copy_code(g.dstate(x_), g.in(u_), n)), true;
      case Emission::Kind::output:
        g.line(what.order == 0 ? copy_code(g.out(y_), g.state(x_), n) : copy_code(g.out(y_, what.order), g.in(u_, what.order - 1), n));
        return true;
    }
    return false;
  }
  // y on x and dx/dt on u, element by element; nothing on the reset input or on x itself.
  Dependence dependence(const Context&, PortRef of, PortRef on) const override {
    if (of.kind == PortRef::Kind::output) return on.kind == PortRef::Kind::state ? Dependence::elementwise : Dependence::none;
    return on == PortRef::input(u_) ? Dependence::elementwise : Dependence::none;
  }
  // Along a direction v of the state: dy = v and dx' = du, both zero where a limit holds.
  bool has_tangent_rule() const override { return true; }
  void output_tangent(const Context& value, const Context& tangent) override {
    auto y = tangent.out(y_);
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
    const auto u = value.in(u_);
    for (Index i = 0; i < d.size(); ++i)
      if (mode_of(x(i), u(i), i) != 0) d(i) = 0;
  }

 private:
  // The limit an element is held at, +1 upper, -1 lower, 0 free: from the major step's modes
  // while they are held, else from the point.
  int live_mode(double x, double u) const { return x >= upper_ && u > 0 ? 1 : x <= lower_ && u < 0 ? -1 : 0; }
  int mode_of(double x, double u, Index i) const { return hold_ && modes_chosen_ ? modes_[static_cast<size_t>(i)] : live_mode(x, u); }
  Index limit_function(Index i) const { return reset_mode_ != "none" ? i - 1 : i; }
  template <class Out>
  void rate(const Context& c, ConstView u, Out&& out) const {
    if (!limited_) {
      out = u;
      return;
    }
    auto x = c.state(x_);
    const auto pushing = c.in(u_);
    for (Index i = 0; i < u.size(); ++i) out(i) = mode_of(x(i), pushing(i), i) != 0 ? 0.0 : u(i);
  }
  Matrix initial_;
  double lower_, upper_;
  std::string reset_mode_;
  bool external_ = false;  // reset to the input x0, not to initial
  Index size_ = 0;
  bool hold_ = false, modes_chosen_ = false;
  std::vector<int> modes_;            // [element]: the limit held at the last major step
  LocatedSwitches<int> located_;      // the limit modes located crossings decided
  Matrix atol_;  // empty: the run's
  bool limited_ = false;
  bool has_previous_ = false, pending_ = false;
  double previous_ = 0;
  long resets_ = 0;
  InputPort u_, reset_, reset_value_;
  StatePort x_;
  OutputPort y_;
};
TERMINUS_REGISTER_BLOCK(Integrator, {.name = "integrator",
                                     .summary = "continuous integrator of a matrix signal",
                                     .formula = "dx/dt = u, y = x, x(0) = initial; optionally held within [lower, upper]",
                                     .derivative_rule = "dy = u (the input itself); d^k y = d^(k-1) u",
                                     .inputs = {{"u", "any dense shape (no direct feedthrough)"},
                                                {"reset", "1x1, only with reset other than \"none\"", true},
                                                {"x0", "the state's shape, only with initial_source = \"external\": the value a reset sets", true}},
                                     .outputs = {{"y", "shape of initial, or of u for a 1x1 initial"}},
                                     .params = {{"initial", "0", "x(0): a matrix, or a scalar for every element"},
                                                {"lower", "-inf", "lower limit of the state"},
                                                {"upper", "inf", "upper limit of the state"},
                                                {"reset", "\"none\"", "reset to initial when the reset input crosses zero (located by the adaptive solvers): \"rising\", \"falling\", \"either\""},
                                                {"initial_source", "\"internal\"", "\"external\": a reset sets the input x0 (read just before the reset), not initial"},
                                                {"atol", "the run's atol", "absolute tolerance of this state for the adaptive solvers: a scalar, or a matrix of its shape (Simulink's per-block absolute tolerance)"}},
                                     .family = "continuous"});

// state_space — x' = A x + B u, y = C x + D u. u feeds through only if D is non-zero.
class StateSpace : public Block {
 public:
  explicit StateSpace(const Params& p)
      : StateSpace(Realisation{p.matrix("A"), p.matrix("B"), p.matrix("C"), p.matrix("D", Matrix())}, p) {}

 protected:
  StateSpace(Realisation r, const Params& p) : StateSpace(checked_linear_system(std::move(r), p)) {}
  explicit StateSpace(LinearSystem s)
      : a_(std::move(s.a)), b_(std::move(s.b)), c_(std::move(s.c)), d_(std::move(s.d)), initial_(std::move(s.initial)), direct_(s.direct) {
    const Index n = a_.rows();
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
  // The same Eigen products, with A, B, C, D and the work vectors as members of the model.
  bool emit(Emitter& g, const Emission& what) const override {
    const Index n = a_.rows();
    auto constant = [&](const Matrix& m, const char* stem) {
      return g.member("Eigen::MatrixXd", stem, "= [] {\n  static constexpr double value[] = " + literal_list(m) + ";\n  return Eigen::MatrixXd(" +
                                                 matrix_view("value", m.rows(), m.cols()) + ");\n}()");
    };
    const std::string x = matrix_view(g.state(x_), n, 1);
    switch (what.kind) {
      case Emission::Kind::initial_state:
        return g.line("{\n  static constexpr double initial[] = " + literal_list(initial_) + ";\n  " + copy_code(g.initial_state(x_), "initial", n) + "\n}"), true;
      case Emission::Kind::state_derivative: {
        const std::string dx = writable_matrix_view(g.dstate(x_), n, 1);
        g.line(dx + ".noalias() = " + constant(a_, "A") + " * " + x + ";");
        g.line(dx + ".noalias() += " + constant(b_, "B") + " * " + matrix_view(g.in(u_), b_.cols(), 1) + ";");
        return true;
      }
      case Emission::Kind::output: break;
    }
    const std::string y = writable_matrix_view(g.out(y_, what.order), c_.rows(), 1);
    if (what.order == 0) {
      g.line(y + ".noalias() = " + constant(c_, "C") + " * " + x + ";");
      if (direct_) g.line(y + ".noalias() += " + constant(d_, "D") + " * " + matrix_view(g.in(u_), b_.cols(), 1) + ";");
      return true;
    }
    const std::string w0 = g.member("Eigen::VectorXd", "x_k", "(" + std::to_string(n) + ")");
    const std::string w1 = g.member("Eigen::VectorXd", "next", "(" + std::to_string(n) + ")");
    g.line(w0 + " = " + x + ";");
    for (int k = 1; k <= what.order; ++k) {
      g.line(w1 + ".noalias() = " + constant(a_, "A") + " * " + w0 + ";");
      if (!(k - 1 > 0 && g.din_is_zero(u_, k - 1))) g.line(w1 + ".noalias() += " + constant(b_, "B") + " * " + matrix_view(g.in(u_, k - 1), b_.cols(), 1) + ";");
      g.line(w0 + ".swap(" + w1 + ");");
    }
    g.line(y + ".noalias() = " + constant(c_, "C") + " * " + w0 + ";");
    if (direct_ && !g.din_is_zero(u_, what.order))
      g.line(y + ".noalias() += " + constant(d_, "D") + " * " + matrix_view(g.in(u_, what.order), b_.cols(), 1) + ";");
    return true;
  }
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
                                     .params = linear_system_parameters("x(0), n x 1"),
                                     .family = "continuous"});

// transfer_fcn — H(s) = num(s)/den(s) (coefficients by descending powers), realised in
// controllable canonical form.
class TransferFunction final : public StateSpace {
 public:
  explicit TransferFunction(const Params& p) : TransferFunction(realise(p.matrix("num"), p.matrix("den")), p) {}

 private:
  TransferFunction(Realisation r, const Params& p) : StateSpace(std::move(r), p) {}
  static Realisation realise(const Matrix& num, const Matrix& den) { return controllable_canonical(num, den); }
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
