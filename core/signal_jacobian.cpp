#include "core/signal_jacobian.hpp"

#include "core/compiled_diagram.hpp"
#include "core/context_wiring.hpp"

#include <map>
#include <tuple>

namespace terminus {

SignalJacobian::SignalJacobian() {
  f_ = declare_input("F");
  x_ = declare_input("X");
  j_ = declare_output("J", [this](const ShapeQuery& q) { return Shape::dense(q[f_].size(), q[x_].size()); });
}

SignalJacobian::~SignalJacobian() = default;

void SignalJacobian::check_shapes(const ShapeQuery& q) const {
  if (q[x_].sparse) throw ShapeError("jacobian(F, X) with respect to a sparse X is not supported", {x_});
}

std::string SignalJacobian::bind(CompiledDiagram& compiled, int self) {
  const Diagram& d = compiled.diagram();
  const SignalRef f = *d.block(self).inputs[0], x = *d.block(self).inputs[1];
  if (x.order != 0) return "jacobian(F, X) with respect to " + d.signal_name(x) + ": take it with respect to a signal, not its derivative";
  if (f == x) {
    identity_ = true;
    return "";
  }
  const std::vector<char> between = d.between(x, f.block);
  if (!between[static_cast<size_t>(f.block)]) return "";  // F does not depend on X: J = 0
  if (f.order != 0) return "jacobian(" + d.signal_name(f) + ", X): of a signal, not its derivative";
  auto new_signal = [&](const Shape& s) {
    storage_.push_back(std::make_unique<Signal>());
    storage_.back()->allocate(s);
    return storage_.back().get();
  };
  std::map<std::pair<int, int>, Signal*> tangent_of;  // (block, port) -> its tangent
  seed_ = new_signal(compiled.shape(x));
  tangent_of[{x.block, x.port}] = seed_;
  std::map<std::tuple<int, int, int>, Signal*> zeros;
  // In evaluation order: the constants, then the schedule.
  std::vector<CompiledDiagram::Node> order = compiled.constant_nodes();
  order.insert(order.end(), compiled.evaluation_order().begin(), compiled.evaluation_order().end());
  for (const auto& node : order) {
    if (node.order != 0 || !between[static_cast<size_t>(node.block)]) continue;
    const DiagramBlock& e = d.block(node.block);
    Block& b = *e.block;
    const std::string which = compiled.describe_block(node.block);
    if (b.state_count() > 0) return which + ", between X and F, has state";
    if (b.derivative_order() < 1 || b.depends_on_time() || b.holds_derivatives())
      return which + ", between X and F, has no tangent rule";
    Context& c = contexts_.emplace_back();
    ContextWiring w(c);
    w.inputs(b.input_count());
    w.outputs(b.output_count());
    for (int u = 0; u < b.input_count(); ++u) {
      const SignalRef in = *e.inputs[u];
      auto t = tangent_of.find({in.block, in.port});
      if (t != tangent_of.end() && in.order > 0) return which + " reads der(" + d.signal_name({in.block, in.port, 0}) + "), which depends on X";
      w.input(u, 0, &compiled.buffer(in), false);
      if (t != tangent_of.end() && b.feedthrough(u) == Feedthrough::direct) {
        w.input(u, 1, t->second, false);
      } else {
        Signal*& z = zeros[{in.block, in.port, in.order}];
        if (!z) z = new_signal(compiled.shape(in));
        w.input(u, 1, z, true);
      }
    }
    for (int p = 0; p < b.output_count(); ++p) {
      const Shape shape = compiled.shape({node.block, p, 0});
      if (shape.sparse) return which + ", between X and F, has a sparse output";
      Signal* t = new_signal(shape);
      tangent_of[{node.block, p}] = t;
      w.output(p, 0, &compiled.buffer({node.block, p, 0}));
      w.output(p, 1, t);
    }
    w.point(compiled.point());
    steps_.push_back({&b, &c});
  }
  result_ = tangent_of.at({f.block, f.port});
  return "";
}

void SignalJacobian::output(const Context& c) {
  Matrix& j = c.out(j_);
  if (identity_ || !result_) {
    j.setZero();
    if (identity_) j.diagonal().setOnes();
    return;
  }
  Matrix& seed = seed_->dense;
  seed.setZero();
  for (Index k = 0; k < seed.size(); ++k) {
    seed(k) = 1;
    for (const Step& s : steps_) s.block->output_derivative(*s.tangent, 1);
    j.col(k) = result_->dense.reshaped();
    seed(k) = 0;
  }
}

}  // namespace terminus
