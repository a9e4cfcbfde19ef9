// Robotics: serial-chain kinematics (Orocos KDL) and a closed polygonal path source.
#include "kernels/polygon_path.hpp"
#include "core/codegen/emitter.hpp"
#include "core/registry.hpp"

#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacdotsolver.hpp>
#include <kdl/chainjnttojacsolver.hpp>

#include <cmath>
#include <memory>

namespace terminus {
namespace {

// serial_chain — the end-effector position f(q) and position Jacobian J(q) of a
// manipulator with revolute joints, given by a standard Denavit–Hartenberg table:
// link i is RotZ(q_i + offset_i) TransZ(d_i) TransX(a_i) RotX(alpha_i) (KDL::Frame::DH).
// The derivative rule is exact: der(f) = J(q) dq, der(J) = Jdot(q, dq), KDL's
// ChainJntToJacDotSolver (base frame, reference point at the end-effector).
class SerialChain : public Block {
 public:
  explicit SerialChain(const Params& p) : SerialChain(p.matrix("a"), p.matrix("alpha"), p.matrix("d"), p.matrix("offset", Matrix())) {}

 protected:
  SerialChain(const Matrix& a, const Matrix& alpha, const Matrix& d, Matrix offset) {
    const Index n = a.size();
    if (n == 0 || n > 64) throw ParameterError("a", "a serial chain needs 1 to 64 joints");
    if (alpha.size() != n || d.size() != n) throw ParameterError("alpha", "parameters 'a', 'alpha' and 'd' must have one entry per joint");
    if (offset.size() == 0) offset = Matrix::Zero(n, 1);
    if (offset.size() != n) throw ParameterError("offset", "parameter 'offset' must have one entry per joint");
    offset_ = offset.reshaped();
    dh_.resize(n, 3);
    dh_ << a.reshaped(), alpha.reshaped(), d.reshaped();
    for (Index i = 0; i < n; ++i) chain_.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::RotZ), KDL::Frame::DH(a(i), alpha(i), d(i), 0.0)));
    joints_ = static_cast<unsigned>(n);
    q_ = declare_input("q");
    f_ = declare_output("f", shape_rules::fixed(Shape::dense(3, 1)));
    j_ = declare_output("J", shape_rules::fixed(Shape::dense(3, n)));
  }

 public:
  void check_shapes(const ShapeQuery& q) const override {
    if (q[q_].rows != joints_ || q[q_].cols != 1 || q[q_].sparse)
      throw ShapeError("the joint angles must be a " + std::to_string(joints_) + "x1 vector", {q_});
  }
  void prepare(const Context&) override {
    position_ = std::make_unique<KDL::ChainFkSolverPos_recursive>(chain_);
    jacobian_ = std::make_unique<KDL::ChainJntToJacSolver>(chain_);
    jacobian_dot_ = std::make_unique<KDL::ChainJntToJacDotSolver>(chain_);
    angles_ = KDL::JntArray(joints_);
    velocities_ = KDL::JntArrayVel(joints_);
    jac_ = KDL::Jacobian(joints_);
    jac_dot_ = KDL::Jacobian(joints_);
  }
  void output(const Context& c) override {
    set_angles(c.in(q_), angles_);
    KDL::Frame tip;
    if (position_->JntToCart(angles_, tip) < 0) throw BlockFault("KDL forward kinematics failed");
    for (int i = 0; i < 3; ++i) c.out(f_)(i) = tip.p(i);
    if (jacobian_->JntToJac(angles_, jac_) < 0) throw BlockFault("KDL Jacobian failed");
    c.out(j_) = jac_.data.topRows(3);
  }
  // der(f) = J dq; der(J) = Jdot(q, dq)
  void output_derivative(const Context& c, int) override {
    const auto dq = c.din(q_, 1);
    c.dout(f_, 1).noalias() = c.out(j_) * dq;
    set_angles(c.in(q_), velocities_.q);
    for (unsigned i = 0; i < joints_; ++i) velocities_.qdot(i) = dq(i);
    if (jacobian_dot_->JntToJacDot(velocities_, jac_dot_) < 0) throw BlockFault("KDL Jacobian derivative failed");
    c.dout(j_, 1) = jac_dot_.data.topRows(3);
  }
  int derivative_order() const override { return 1; }
  // The same KDL solvers, members of the model, on a chain built from the same table.
  bool emit(Emitter& g, const Emission& what) const override {
    for (const char* h : {"<kdl/chain.hpp>", "<kdl/chainfksolverpos_recursive.hpp>", "<kdl/chainjnttojacsolver.hpp>", "<kdl/chainjnttojacdotsolver.hpp>"})
      g.include(h);
    g.link("orocos_kdl", "${orocos_kdl_LIBRARIES}", "${orocos_kdl_INCLUDE_DIRS}");
    std::string segments;
    for (Index i = 0; i < dh_.rows(); ++i)
      segments += "  c.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::RotZ), KDL::Frame::DH(" + literal(dh_(i, 0)) + ", " + literal(dh_(i, 1)) + ", " +
                  literal(dh_(i, 2)) + ", 0.0)));\n";
    const std::string n = std::to_string(joints_);
    const std::string chain = g.member("KDL::Chain", "chain", "= [] {\n  KDL::Chain c;\n" + segments + "  return c;\n}()");
    const std::string q = g.in(q_), offsets = "{\n  static constexpr double offset[] = " + literal_list(offset_) + ";\n";
    auto topRows = [&](const std::string& jacobian, const std::string& out) {
      return writable_matrix_view(out, 3, joints_) + " = " + jacobian + ".data.topRows(3);";
    };
    if (what.order == 0) {
      const std::string fk = g.member("KDL::ChainFkSolverPos_recursive", "position", "(" + chain + ")");
      const std::string jac = g.member("KDL::ChainJntToJacSolver", "jacobian", "(" + chain + ")");
      const std::string angles = g.member("KDL::JntArray", "angles", "(" + n + ")"), j = g.member("KDL::Jacobian", "jac", "(" + n + ")");
      g.line(offsets + "  for (unsigned i = 0; i < " + n + "; ++i) " + angles + "(i) = " + q + "[i] + offset[i];\n}");
      g.line("KDL::Frame tip;");
      g.fault_if(fk + ".JntToCart(" + angles + ", tip) < 0", "KDL forward kinematics failed");
      g.line("for (int i = 0; i < 3; ++i) " + g.out(f_) + "[i] = tip.p(i);");
      g.fault_if(jac + ".JntToJac(" + angles + ", " + j + ") < 0", "KDL Jacobian failed");
      g.line(topRows(j, g.out(j_)));
      return true;
    }
    const std::string dot = g.member("KDL::ChainJntToJacDotSolver", "jacobian_dot", "(" + chain + ")");
    const std::string velocities = g.member("KDL::JntArrayVel", "velocities", "(" + n + ")"), jd = g.member("KDL::Jacobian", "jac_dot", "(" + n + ")");
    const std::string dq = g.in(q_, 1);
    g.line(writable_matrix_view(g.out(f_, 1), 3, 1) + ".noalias() = " + matrix_view(g.out(j_), 3, joints_) + " * " + matrix_view(dq, joints_, 1) + ";");
    g.line(offsets + "  for (unsigned i = 0; i < " + n + "; ++i) " + velocities + ".q(i) = " + q + "[i] + offset[i];\n}");
    g.line("for (unsigned i = 0; i < " + n + "; ++i) " + velocities + ".qdot(i) = " + dq + "[i];");
    g.fault_if(dot + ".JntToJacDot(" + velocities + ", " + jd + ") < 0", "KDL Jacobian derivative failed");
    g.line(topRows(jd, g.out(j_, 1)));
    return true;
  }

 private:
  void set_angles(ConstView q, KDL::JntArray& out) const {
    for (unsigned i = 0; i < joints_; ++i) out(i) = q(i) + offset_(i);
  }
  KDL::Chain chain_;
  Matrix dh_;  // a, alpha, d: a column each, a row per joint
  unsigned joints_ = 0;
  Vector offset_;
  std::unique_ptr<KDL::ChainFkSolverPos_recursive> position_;
  std::unique_ptr<KDL::ChainJntToJacSolver> jacobian_;
  std::unique_ptr<KDL::ChainJntToJacDotSolver> jacobian_dot_;
  KDL::JntArray angles_;
  KDL::JntArrayVel velocities_;
  KDL::Jacobian jac_, jac_dot_;
  InputPort q_;
  OutputPort f_, j_;
};
TERMINUS_REGISTER_BLOCK(SerialChain, {.name = "serial_chain",
                                      .summary = "end-effector position and Jacobian of a revolute chain from a DH table (Orocos KDL)",
                                      .formula = "link i: RotZ(q_i + offset_i) TransZ(d_i) TransX(a_i) RotX(alpha_i); f = tip position, J = df/dq",
                                      .derivative_rule = "der(f) = J dq; der(J) = Jdot(q, dq) (KDL ChainJntToJacDotSolver)",
                                      .inputs = {{"q", "n x 1 joint angles (rad)"}},
                                      .outputs = {{"f", "3x1 position (m)"}, {"J", "3 x n position Jacobian"}},
                                      .params = {{"a", "", "link lengths a_i (m)"},
                                                 {"alpha", "", "link twists alpha_i (rad)"},
                                                 {"d", "", "link offsets d_i (m)"},
                                                 {"offset", "0", "joint angle offsets (rad)"}},
                                      .family = "robotics"});

// puma560 — serial_chain with the PUMA560 table of the paper, section 4: standard DH,
// twists [pi/2, 0, -pi/2, pi/2, -pi/2, 0], a2 = 0.4318, a3 = 0.0203, d4 = 0.4318 and the
// tool at d6 = 0.25625 along z6 (L = [0.4318, 0.0203, 0.4318, 0.25625] m), d3 a parameter.
// Joint 6 turns about the tool axis, so it never moves the position: J(:, 6) = 0.
class Puma560 final : public SerialChain {
 public:
  explicit Puma560(const Params& p) : SerialChain(table_a(), table_alpha(), table_d(p.scalar("d3", 0.0)), Matrix()) {}

 private:
  static Matrix table_a() { return (Matrix(6, 1) << 0, 0.4318, 0.0203, 0, 0, 0).finished(); }
  static Matrix table_alpha() { return (Matrix(6, 1) << M_PI / 2, 0, -M_PI / 2, M_PI / 2, -M_PI / 2, 0).finished(); }
  static Matrix table_d(double d3) { return (Matrix(6, 1) << 0, 0, d3, 0.4318, 0, 0.25625).finished(); }
};
TERMINUS_REGISTER_BLOCK(Puma560, {.name = "puma560",
                                  .summary = "PUMA560 position kinematics with the paper's link lengths (Orocos KDL)",
                                  .formula = "standard DH: alpha = [pi/2, 0, -pi/2, pi/2, -pi/2, 0], a = [0, 0.4318, 0.0203, 0, 0, 0], "
                                             "d = [0, 0, d3, 0.4318, 0, 0.25625]",
                                  .derivative_rule = "der(f) = J dq; der(J) = Jdot(q, dq)",
                                  .inputs = {{"q", "6x1 joint angles (rad)"}},
                                  .outputs = {{"f", "3x1 tool position (m)"}, {"J", "3x6 position Jacobian"}},
                                  .params = {{"d3", "0", "shoulder offset d3 (m); the paper's table has none"}},
                                  .family = "robotics"});

// polygon_path — a closed path through the columns of `vertices`, one side per
// period/N, each traversed with the smooth time law s(tau) = L sin^2(pi tau / (2 T_side)),
// so the velocity is zero at every vertex. Periodic with `period`.
class PolygonPath final : public Block {
 public:
  explicit PolygonPath(const Params& p) : vertices_(p.matrix("vertices")), period_(p.scalar("period", 6.0, Range::positive())) {
    if (vertices_.cols() < 2) throw ParameterError("vertices", "a path needs at least 2 vertices (one per column)");
    side_time_ = period_ / static_cast<double>(vertices_.cols());
    r_ = declare_output("r", shape_rules::fixed(Shape::dense(vertices_.rows(), 1)));
  }
  void output(const Context& c) override { evaluate(c.time(), 0, c.out(r_)); }
  // s = L (1 - cos(2 w tau))/2 with w = pi/(2 T_side): d^k s = -(L/2) (2w)^k cos(2 w tau + k pi/2)
  void output_derivative(const Context& c, int order) override { evaluate(c.time(), order, c.dout(r_, order)); }
  int derivative_order() const override { return any_order; }
  bool depends_on_time() const override { return true; }
  bool emit(Emitter& g, const Emission& what) const override {
    g.include("kernels/polygon_path.hpp");
    g.line("{\n  static constexpr double vertices[] = " + literal_list(vertices_) + ";\n  " + kernel_prefix + "polygon_path(" + g.time() + ", " +
           std::to_string(what.order) + ", vertices, " + std::to_string(vertices_.rows()) + ", " + std::to_string(vertices_.cols()) + ", " +
           literal(period_) + ", " + literal(side_time_) + ", " + g.out(r_, what.order) + ");\n}");
    return true;
  }

 private:
  void evaluate(double t, int order, View r) const {
    kernels::polygon_path(t, order, vertices_.data(), vertices_.rows(), vertices_.cols(), period_, side_time_, r.data());
  }
  Matrix vertices_;
  double period_, side_time_;
  OutputPort r_;
};
TERMINUS_REGISTER_BLOCK(PolygonPath, {.name = "polygon_path",
                                      .summary = "closed polygonal path with a smooth time law, zero velocity at the vertices",
                                      .formula = "side k from V_k to V_k+1 over T/N: r = V_k + sin^2(pi tau/(2 T/N)) (V_k+1 - V_k)",
                                      .derivative_rule = "exact at every order (cosines of tau)",
                                      .outputs = {{"r", "rows of vertices x 1"}},
                                      .params = {{"vertices", "", "one vertex per column, the first is the start"},
                                                 {"period", "6", "time for the whole loop (s)"}},
                                      .family = "robotics"});

}  // namespace
}  // namespace terminus
