// Blocks that switch: sign, abs, saturate, compare, switch, relay, hit_crossing and stop_when.
// Each declares zero-crossing functions of its inputs (core/block.hpp); where the adaptive
// solvers locate crossings, each keeps the mode chosen at the last major step inside a step
// (Simulink's modes), so that its outputs are smooth there and switch exactly at the crossing.
#include "blocks/located_switches.hpp"
#include "core/registry.hpp"

#include <cmath>
#include <limits>

namespace terminus {
namespace {

double sign_of(double u) { return static_cast<double>((u > 0) - (u < 0)); }

// The modes of an element-wise switching block: one per element, chosen from the inputs at each
// major step while held, else from the inputs at every evaluation.
class Modes {
 public:
  void hold(bool held) { held_ = held; }
  void reset() {
    chosen_ = false;
    located_.clear();
  }
  void operating_point(StateArchive& a) {
    a("chosen", chosen_);
    a("modes", modes_);
    located_.operating_point(a);
  }
  bool held() const { return held_ && chosen_; }
  double operator[](Index i) const { return modes_[i]; }
  // A located crossing decides element i's next mode, whatever its input's sign at the step's end.
  void force(Index i, double mode) { located_.decide(i, mode); }
  // At the major step at t: modes from the inputs, then those the crossings decided.
  template <class Choose>
  void choose_at_major_step(double t, Index n, Choose&& mode_of) {
    modes_.resize(n);
    for (Index i = 0; i < n; ++i) modes_[i] = mode_of(i);
    located_.apply(t, [&](Index i, double mode) { modes_[i] = mode; });
    chosen_ = true;
  }

 private:
  bool held_ = false, chosen_ = false;
  Vector modes_;
  LocatedSwitches<double> located_;
};

// Just past `level` in the direction crossed.
double past(double level, int direction) {
  return std::nextafter(level, direction > 0 ? std::numeric_limits<double>::infinity() : -std::numeric_limits<double>::infinity());
}

// An element-wise block y_i = f(u_i, mode_i) that switches where u_i - level_j crosses 0.
class ElementSwitch : public Block {
 public:
  ElementSwitch() {
    u_ = declare_input("u");
    y_ = declare_output("y", shape_rules::dense_like(u_));
  }
  void check_shapes(const ShapeQuery& q) const override {
    if (q[u_].sparse) throw ShapeError("the input must be dense", {u_});
  }
  void prepare(const Context& c) override { size_ = c.input_shape(u_).size(); }
  Dependence dependence(const Context&, PortRef, PortRef) const override { return Dependence::elementwise; }
  bool observes_major_steps() const override { return true; }
  void reset() override { modes_.reset(); }
  void operating_point(const Context&, StateArchive& a) override { modes_.operating_point(a); }
  void hold_modes(bool held) override { modes_.hold(held); }
  void major_step(const Context& c) override {
    const auto u = c.in(u_);
    modes_.choose_at_major_step(c.time(), size_, [&](Index i) { return mode_of(u(i)); });
  }
  void zero_crossing_located(Index i, int direction) override {
    modes_.force(i % size_, mode_of(past(levels()[static_cast<size_t>(i / size_)], direction)));
  }
  Index zero_crossing_count() const override { return size_ * static_cast<Index>(levels().size()); }
  void zero_crossings(const Context& c, double* g) const override {
    const auto u = c.in(u_);
    const auto& l = levels();
    for (size_t j = 0; j < l.size(); ++j)
      for (Index i = 0; i < size_; ++i) g[static_cast<Index>(j) * size_ + i] = u(i) - l[j];
  }
  void output(const Context& c) override {
    const auto u = c.in(u_);
    auto y = c.out(y_);
    for (Index i = 0; i < size_; ++i) y(i) = value(u(i), mode(u(i), i));
  }
  // Smooth inside a mode: d^k y = slope(mode) d^k u.
  void output_derivative(const Context& c, int order) override {
    const auto u = c.in(u_);
    auto d = c.dout(y_, order);
    if (c.din_is_zero(u_, order)) {
      d.setZero();
      return;
    }
    const auto du = c.din(u_, order);
    for (Index i = 0; i < size_; ++i) d(i) = slope(mode(u(i), i)) * du(i);
  }
  int derivative_order() const override { return any_order; }

 protected:
  virtual double mode_of(double u) const = 0;
  virtual double value(double u, double mode) const = 0;
  virtual double slope(double mode) const = 0;
  virtual const std::vector<double>& levels() const = 0;
  double mode(double u, Index i) const { return modes_.held() ? modes_[i] : mode_of(u); }

 private:
  Modes modes_;
  Index size_ = 0;
  InputPort u_;
  OutputPort y_;
};

const std::vector<double> at_zero{0.0};

// sign — y = sgn(u).
class Sign final : public ElementSwitch {
 public:
  explicit Sign(const Params&) {}

 protected:
  double mode_of(double u) const override { return sign_of(u); }
  double value(double, double mode) const override { return mode; }
  double slope(double) const override { return 0; }
  const std::vector<double>& levels() const override { return at_zero; }
};
TERMINUS_REGISTER_BLOCK(Sign, {.name = "sign",
                               .summary = "signum, element-wise; switches at located zero crossings of u",
                               .formula = "y = sgn(u)",
                               .derivative_rule = "dy = 0",
                               .inputs = {{"u", "any dense shape"}},
                               .outputs = {{"y", "shape of u"}},
                               .family = "discontinuities"});

// abs — y = |u| = sgn(u) u, with the sign as its mode.
class Abs final : public ElementSwitch {
 public:
  explicit Abs(const Params&) {}

 protected:
  double mode_of(double u) const override { return u < 0 ? -1.0 : 1.0; }
  double value(double u, double mode) const override { return mode * u; }
  double slope(double mode) const override { return mode; }
  const std::vector<double>& levels() const override { return at_zero; }
};
TERMINUS_REGISTER_BLOCK(Abs, {.name = "abs",
                              .summary = "absolute value, element-wise; switches at located zero crossings of u",
                              .formula = "y = |u|",
                              .derivative_rule = "dy = sgn(u) du",
                              .inputs = {{"u", "any dense shape"}},
                              .outputs = {{"y", "shape of u"}},
                              .family = "discontinuities"});

// saturate — Simulink's Saturation: y = min(max(u, lower), upper), with the limit held as mode.
class Saturate final : public ElementSwitch {
 public:
  explicit Saturate(const Params& p) : levels_{p.scalar("lower", -1.0), p.scalar("upper", 1.0)} {
    if (!(levels_[0] < levels_[1])) throw ParameterError("upper", "parameter 'upper' must be greater than 'lower'");
  }

 protected:
  double mode_of(double u) const override { return u <= levels_[0] ? -1.0 : u >= levels_[1] ? 1.0 : 0.0; }
  double value(double u, double mode) const override { return mode < 0 ? levels_[0] : mode > 0 ? levels_[1] : u; }
  double slope(double mode) const override { return mode == 0 ? 1.0 : 0.0; }
  const std::vector<double>& levels() const override { return levels_; }

 private:
  std::vector<double> levels_;
};
TERMINUS_REGISTER_BLOCK(Saturate, {.name = "saturate",
                                   .summary = "Simulink's Saturation: u limited to [lower, upper], switching at located crossings",
                                   .formula = "y = min(max(u, lower), upper)",
                                   .derivative_rule = "dy = du between the limits, 0 at them",
                                   .inputs = {{"u", "any dense shape"}},
                                   .outputs = {{"y", "shape of u"}},
                                   .params = {{"lower", "-1", "lower limit"}, {"upper", "1", "upper limit"}},
                                   .family = "discontinuities"});

// compare — Simulink's Relational Operator: y = (a op b) as 1 or 0, element-wise (a 1x1 side
// broadcasts). <, <=, >, >= switch where a - b crosses 0; == and ~= have no crossing to locate.
class Compare final : public Block {
 public:
  explicit Compare(const Params& p) : op_(operator_of(p.choice("op", "<", {"<", "<=", ">", ">=", "==", "~="}))) {
    a_ = declare_input("a");
    b_ = declare_input("b");
    y_ = declare_output("y", [this](const ShapeQuery& q) {
      const Shape a = q[a_], b = q[b_];
      return a.is_scalar() ? Shape::dense(b.rows, b.cols) : Shape::dense(a.rows, a.cols);
    });
  }
  void check_shapes(const ShapeQuery& q) const override {
    const Shape a = q[a_], b = q[b_];
    if (a.sparse || b.sparse) throw ShapeError("compare needs dense inputs", {a_, b_});
    if (!a.is_scalar() && !b.is_scalar() && !a.same_size(b)) throw ShapeError("compare's inputs differ in size: " + a.str() + " and " + b.str(), {a_, b_});
  }
  void prepare(const Context& c) override { size_ = c.output_shape(y_).size(); }
  Dependence dependence(const Context&, PortRef, PortRef) const override { return Dependence::none; }
  bool observes_major_steps() const override { return locatable(); }
  void reset() override { modes_.reset(); }
  void operating_point(const Context&, StateArchive& a) override { modes_.operating_point(a); }
  void hold_modes(bool held) override { modes_.hold(held); }
  void major_step(const Context& c) override {
    modes_.choose_at_major_step(c.time(), size_, [&](Index i) { return holds(difference(c, i)) ? 1.0 : 0.0; });
  }
  void zero_crossing_located(Index i, int direction) override { modes_.force(i, holds(past(0, direction)) ? 1.0 : 0.0); }
  Index zero_crossing_count() const override { return locatable() ? size_ : 0; }
  void zero_crossings(const Context& c, double* g) const override {
    for (Index i = 0; i < size_; ++i) g[i] = difference(c, i);
  }
  void output(const Context& c) override {
    auto y = c.out(y_);
    for (Index i = 0; i < size_; ++i) y(i) = modes_.held() ? modes_[i] : (holds(difference(c, i)) ? 1.0 : 0.0);
  }
  void output_derivative(const Context& c, int order) override { c.dout(y_, order).setZero(); }
  int derivative_order() const override { return any_order; }

 private:
  enum class Op { less, less_equal, greater, greater_equal, equal, not_equal };
  static Op operator_of(const std::string& op) {
    return op == "<" ? Op::less : op == "<=" ? Op::less_equal : op == ">" ? Op::greater : op == ">=" ? Op::greater_equal
           : op == "==" ? Op::equal : Op::not_equal;
  }
  bool locatable() const { return op_ != Op::equal && op_ != Op::not_equal; }
  double difference(const Context& c, Index i) const {
    const Matrix &a = c.in(a_), &b = c.in(b_);
    return a(a.size() == 1 ? 0 : i) - b(b.size() == 1 ? 0 : i);
  }
  bool holds(double d) const {
    switch (op_) {
      case Op::less: return d < 0;
      case Op::less_equal: return d <= 0;
      case Op::greater: return d > 0;
      case Op::greater_equal: return d >= 0;
      case Op::equal: return d == 0;
      case Op::not_equal: break;
    }
    return d != 0;
  }
  Op op_;
  Modes modes_;
  Index size_ = 0;
  InputPort a_, b_;
  OutputPort y_;
};
TERMINUS_REGISTER_BLOCK(Compare, {.name = "compare",
                                  .summary = "Simulink's Relational Operator: 1 where a op b holds, else 0",
                                  .formula = "y = (a op b), element-wise; a 1x1 side broadcasts",
                                  .derivative_rule = "dy = 0",
                                  .inputs = {{"a", "any dense shape, or 1x1"}, {"b", "any dense shape, or 1x1"}},
                                  .outputs = {{"y", "the larger of the shapes"}},
                                  .params = {{"op", "\"<\"", "\"<\", \"<=\", \">\", \">=\", \"==\" or \"~=\""}},
                                  .family = "discontinuities"});

// switch — Simulink's Switch: y = u1 where the control u2 passes the criterion, else u3.
class Switch final : public Block {
 public:
  explicit Switch(const Params& p)
      : criterion_(criterion_of(p.choice("criterion", ">=", {">=", ">", "~=0"}))), threshold_(p.scalar("threshold", 0.0)) {
    u1_ = declare_input("u1");
    u2_ = declare_input("u2");
    u3_ = declare_input("u3");
    y_ = declare_output("y", shape_rules::dense_like(u1_));
  }
  void check_shapes(const ShapeQuery& q) const override {
    if (!q[u2_].is_scalar()) throw ShapeError("the control input u2 must be 1x1", {u2_});
    if (q[u1_].sparse || q[u3_].sparse || !q[u1_].same_size(q[u3_]))
      throw ShapeError("u1 and u3 must be dense and of one size; they are " + q[u1_].str() + " and " + q[u3_].str(), {u1_, u3_});
  }
  bool observes_major_steps() const override { return true; }
  void reset() override { modes_.reset(); }
  void operating_point(const Context&, StateArchive& a) override { modes_.operating_point(a); }
  void hold_modes(bool held) override { modes_.hold(held); }
  void major_step(const Context& c) override {
    modes_.choose_at_major_step(c.time(), 1, [&](Index) { return passes(c.in(u2_)(0, 0)) ? 1.0 : 0.0; });
  }
  void zero_crossing_located(Index, int direction) override {
    modes_.force(0, passes(past(level(), direction)) ? 1.0 : 0.0);
  }
  Index zero_crossing_count() const override { return 1; }
  void zero_crossings(const Context& c, double* g) const override { g[0] = c.in(u2_)(0, 0) - level(); }
  void output(const Context& c) override { c.out(y_) = first(c) ? c.in(u1_) : c.in(u3_); }
  void output_derivative(const Context& c, int order) override {
    const InputPort u = first(c) ? u1_ : u3_;
    if (c.din_is_zero(u, order)) c.dout(y_, order).setZero();
    else c.dout(y_, order) = c.din(u, order);
  }
  int derivative_order() const override { return any_order; }

 private:
  enum class Criterion { at_least, above, nonzero };
  static Criterion criterion_of(const std::string& c) { return c == ">=" ? Criterion::at_least : c == ">" ? Criterion::above : Criterion::nonzero; }
  double level() const { return criterion_ == Criterion::nonzero ? 0.0 : threshold_; }
  bool passes(double v) const {
    return criterion_ == Criterion::at_least ? v >= threshold_ : criterion_ == Criterion::above ? v > threshold_ : v != 0;
  }
  bool first(const Context& c) const { return modes_.held() ? modes_[0] > 0 : passes(c.in(u2_)(0, 0)); }
  Criterion criterion_;
  double threshold_;
  Modes modes_;
  InputPort u1_, u2_, u3_;
  OutputPort y_;
};
TERMINUS_REGISTER_BLOCK(Switch, {.name = "switch",
                                 .summary = "Simulink's Switch: u1 where the control u2 passes the criterion, else u3",
                                 .formula = "y = u1 if u2 >= threshold (or > threshold, or u2 ~= 0), else u3",
                                 .derivative_rule = "d^k y = d^k of the input passed",
                                 .inputs = {{"u1", "any dense shape"}, {"u2", "1x1, the control"}, {"u3", "the shape of u1"}},
                                 .outputs = {{"y", "shape of u1"}},
                                 .params = {{"criterion", "\">=\"", "\">=\", \">\" (against threshold) or \"~=0\""},
                                            {"threshold", "0", "the control's threshold"}},
                                 .family = "discontinuities"});

// relay — Simulink's Relay, element-wise with hysteresis: on once u reaches on_point, off once it
// falls to off_point; it switches only at major steps (at located crossings, with an adaptive solver).
class Relay final : public Block {
 public:
  explicit Relay(const Params& p)
      : on_point_(p.scalar("on_point", std::numeric_limits<double>::epsilon())),
        off_point_(p.scalar("off_point", std::numeric_limits<double>::epsilon())),
        on_value_(p.scalar("on_value", 1.0)),
        off_value_(p.scalar("off_value", 0.0)) {
    if (off_point_ > on_point_) throw ParameterError("off_point", "parameter 'off_point' must not exceed 'on_point'");
    u_ = declare_input("u");
    y_ = declare_output("y", shape_rules::dense_like(u_));
  }
  void check_shapes(const ShapeQuery& q) const override {
    if (q[u_].sparse) throw ShapeError("the input must be dense", {u_});
  }
  void prepare(const Context& c) override { size_ = c.input_shape(u_).size(); }
  Dependence dependence(const Context&, PortRef, PortRef) const override { return Dependence::none; }
  bool observes_major_steps() const override { return true; }
  void reset() override {
    located_.clear();
    on_.clear();
    switches_ = 0;
  }
  void operating_point(const Context&, StateArchive& a) override {
    a("on", on_);
    a("switches", switches_);
    located_.operating_point(a);
  }
  void major_step(const Context& c) override {
    const auto u = c.in(u_);
    if (on_.empty()) {  // the start: on where u has reached the on point
      on_.resize(static_cast<size_t>(size_));
      for (Index i = 0; i < size_; ++i) on_[static_cast<size_t>(i)] = u(i) >= on_point_;
      return;
    }
    next_.resize(on_.size());
    for (Index i = 0; i < size_; ++i) {
      const bool on = on_[static_cast<size_t>(i)];
      next_[static_cast<size_t>(i)] = on ? !(u(i) <= off_point_) : u(i) >= on_point_;
    }
    located_.apply(c.time(), [&](Index i, bool on) { next_[static_cast<size_t>(i)] = on; });
    for (size_t i = 0; i < on_.size(); ++i) switches_ += next_[i] != on_[i];
    on_.swap(next_);
  }
  // The on point reached (function i < size), or the off point (i - size).
  void zero_crossing_located(Index i, int) override { located_.decide(i % size_, i < size_); }
  // While off, u - on_point rising switches it on; while on, u - off_point falling switches it off.
  Index zero_crossing_count() const override { return 2 * size_; }
  int zero_crossing_direction(Index i) const override { return i < size_ ? +1 : -1; }
  void zero_crossings(const Context& c, double* g) const override {
    const auto u = c.in(u_);
    for (Index i = 0; i < size_; ++i) {
      const bool on = is_on(u, i);
      g[i] = on ? 1.0 : u(i) - on_point_;
      g[size_ + i] = on ? u(i) - off_point_ : -1.0;
    }
  }
  void output(const Context& c) override {
    const auto u = c.in(u_);
    auto y = c.out(y_);
    for (Index i = 0; i < size_; ++i) y(i) = is_on(u, i) ? on_value_ : off_value_;
  }
  void output_derivative(const Context& c, int order) override { c.dout(y_, order).setZero(); }
  int derivative_order() const override { return any_order; }
  std::vector<BlockStatistic> statistics() const override { return {{"switches", static_cast<double>(switches_)}}; }

 private:
  bool is_on(ConstView u, Index i) const { return on_.empty() ? u(i) >= on_point_ : static_cast<bool>(on_[static_cast<size_t>(i)]); }
  double on_point_, off_point_, on_value_, off_value_;
  std::vector<char> on_, next_;  // each element's state, and the next one's while it is chosen
  LocatedSwitches<bool> located_;  // on or off, as a located crossing decided
  long switches_ = 0;
  Index size_ = 0;
  InputPort u_;
  OutputPort y_;
};
TERMINUS_REGISTER_BLOCK(Relay, {.name = "relay",
                                .summary = "Simulink's Relay: on_value once u reaches on_point, off_value once it falls to off_point",
                                .formula = "on: while u > off_point; off: while u < on_point (hysteresis); on at the start where u >= on_point",
                                .derivative_rule = "dy = 0",
                                .inputs = {{"u", "any dense shape"}},
                                .outputs = {{"y", "shape of u"}},
                                .params = {{"on_point", "eps", "switch-on point"},
                                           {"off_point", "eps", "switch-off point (at most on_point)"},
                                           {"on_value", "1", "output when on"},
                                           {"off_value", "0", "output when off"}},
                                .family = "discontinuities"});

// hit_crossing — Simulink's Hit Crossing: makes the solver step onto each crossing of u through
// offset, and outputs 1 at the major step of the crossing, 0 elsewhere.
class HitCrossing final : public Block {
 public:
  explicit HitCrossing(const Params& p)
      : offset_(p.scalar("offset", 0.0)), direction_(p.choice("direction", "either", {"either", "rising", "falling"})) {
    u_ = declare_input("u");
    y_ = declare_output("y", shape_rules::fixed(Shape::scalar()));
  }
  void check_shapes(const ShapeQuery& q) const override {
    if (!q[u_].is_scalar()) throw ShapeError("hit_crossing's input must be 1x1", {u_});
  }
  Dependence dependence(const Context&, PortRef, PortRef) const override { return Dependence::none; }
  bool observes_major_steps() const override { return true; }
  void reset() override {
    started_ = false;
    hit_time_ = std::numeric_limits<double>::quiet_NaN();
    hits_ = 0;
  }
  void operating_point(const Context&, StateArchive& a) override {
    a("started", started_);
    a("located", located_);
    a("previous", previous_);
    a("hit_time", hit_time_);
    a("hits", hits_);
  }
  void zero_crossing_located(Index, int) override { located_ = true; }
  void major_step(const Context& c) override {
    const double g = c.in(u_)(0, 0) - offset_;
    if (started_ && c.time() != hit_time_) {
      const bool rising = previous_ < 0 && g >= 0, falling = previous_ > 0 && g <= 0;
      if (located_ || (direction_ != "falling" && rising) || (direction_ != "rising" && falling)) {
        hit_time_ = c.time();
        ++hits_;
      }
    }
    previous_ = g;
    started_ = true;
    located_ = false;
  }
  Index zero_crossing_count() const override { return 1; }
  int zero_crossing_direction(Index) const override { return direction_ == "rising" ? 1 : direction_ == "falling" ? -1 : 0; }
  void zero_crossings(const Context& c, double* g) const override { g[0] = c.in(u_)(0, 0) - offset_; }
  void output(const Context& c) override { c.out(y_)(0, 0) = c.time() == hit_time_ ? 1.0 : 0.0; }
  void output_derivative(const Context& c, int order) override { c.dout(y_, order).setZero(); }
  int derivative_order() const override { return any_order; }
  std::vector<BlockStatistic> statistics() const override { return {{"hits", static_cast<double>(hits_)}}; }

 private:
  double offset_;
  std::string direction_;
  bool started_ = false, located_ = false;
  double previous_ = 0, hit_time_ = std::numeric_limits<double>::quiet_NaN();
  long hits_ = 0;
  InputPort u_;
  OutputPort y_;
};
TERMINUS_REGISTER_BLOCK(HitCrossing, {.name = "hit_crossing",
                                      .summary = "Simulink's Hit Crossing: a step onto each crossing of u through offset, and 1 there",
                                      .formula = "y = 1 at the major step where u crossed offset (in the direction asked), else 0",
                                      .derivative_rule = "dy = 0",
                                      .inputs = {{"u", "1x1"}},
                                      .outputs = {{"y", "1x1"}},
                                      .params = {{"offset", "0", "the level crossed"},
                                                 {"direction", "\"either\"", "\"either\", \"rising\" or \"falling\""}},
                                      .family = "discontinuities"});

// stop_when — Simulink's Stop Simulation: ends the run at the first major step where its input
// is non-zero. Fed by a comparison, the run ends at the located crossing.
class StopWhen final : public Block {
 public:
  explicit StopWhen(const Params&) {
    u_ = declare_input("condition");
    y_ = declare_output("y", shape_rules::fixed(Shape::scalar()));
  }
  void check_shapes(const ShapeQuery& q) const override {
    if (!q[u_].is_scalar()) throw ShapeError("stop_when's condition must be 1x1", {u_});
  }
  Dependence dependence(const Context&, PortRef, PortRef) const override { return Dependence::none; }
  bool observes_major_steps() const override { return true; }
  void reset() override { stop_ = false; }
  void operating_point(const Context&, StateArchive& a) override { a("stop", stop_); }
  void major_step(const Context& c) override { stop_ = stop_ || c.in(u_)(0, 0) != 0; }
  std::string stop_requested() const override { return stop_ ? "its condition became true" : ""; }
  void output(const Context& c) override { c.out(y_)(0, 0) = c.in(u_)(0, 0) != 0 ? 1.0 : 0.0; }
  void output_derivative(const Context& c, int order) override { c.dout(y_, order).setZero(); }
  int derivative_order() const override { return any_order; }

 private:
  bool stop_ = false;
  InputPort u_;
  OutputPort y_;
};
TERMINUS_REGISTER_BLOCK(StopWhen, {.name = "stop_when",
                                   .summary = "Simulink's Stop Simulation: ends the run (exit 0) where the condition is first non-zero",
                                   .formula = "stops at the first major step with condition ~= 0; y = (condition ~= 0)",
                                   .derivative_rule = "dy = 0",
                                   .inputs = {{"condition", "1x1"}},
                                   .outputs = {{"y", "1x1"}},
                                   .family = "discontinuities"});

}  // namespace
}  // namespace terminus
