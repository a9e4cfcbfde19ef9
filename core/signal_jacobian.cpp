#include "core/signal_jacobian.hpp"

#include "core/compiled_diagram.hpp"
#include "core/context_wiring.hpp"
#include "core/limits.hpp"

#include <map>
#include <tuple>

namespace terminus {

SignalJacobian::SignalJacobian() {
  f_ = declare_input("F");
  x_ = declare_input("X");
  j_ = declare_output("J", [this](const ShapeQuery& q) {
    const Index rows = q[f_].size(), cols = q[x_].size();
    return cols >= sparse_from ? Shape{rows, cols, true} : Shape::dense(rows, cols);
  });
}

SignalJacobian::~SignalJacobian() = default;

void SignalJacobian::check_shapes(const ShapeQuery& q) const {
  if (q[x_].sparse) throw ShapeError("jacobian(F, X) with respect to a sparse X is not supported", {x_});
}

void SignalJacobian::prepare(const Context& c) {
  bind();
  if (c.output_shape(j_).sparse) build_pattern(c.out_sparse(j_));
}

std::vector<BlockStatistic> SignalJacobian::statistics() const {
  if (coloured_.columns.empty()) return {};
  return {{"colours", static_cast<double>(coloured_.colours())}};
}

void SignalJacobian::bind() {
  CompiledDiagram& compiled = *diagram_;
  const int self = self_;
  const Diagram& d = compiled.diagram();
  auto fail = [](const std::string& why) { throw std::runtime_error("jacobian(F, X): " + why); };
  const SignalRef f = *d.block(self).inputs[0], x = *d.block(self).inputs[1];
  if (x.order != 0) fail("with respect to " + d.signal_name(x) + ": take it with respect to a signal, not its derivative");
  if (f == x) {
    identity_ = true;
    return;
  }
  const std::vector<char> between = d.between(x, f.block);
  if (!between[static_cast<size_t>(f.block)]) return;  // F does not depend on X: J = 0
  if (f.order != 0) fail("of " + d.signal_name(f) + ": of a signal, not its derivative");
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
    if (b.state_count() > 0) fail(which + ", between X and F, has state");
    if (b.derivative_order() < 1 || b.depends_on_time() || b.holds_derivatives()) fail(which + ", between X and F, has no tangent rule");
    Context& c = contexts_.emplace_back();
    ContextWiring w(c);
    w.inputs(b.input_count());
    w.outputs(b.output_count());
    for (int u = 0; u < b.input_count(); ++u) {
      const SignalRef in = *e.inputs[u];
      auto t = tangent_of.find({in.block, in.port});
      if (t != tangent_of.end() && in.order > 0) fail(which + " reads der(" + d.signal_name({in.block, in.port, 0}) + "), which depends on X");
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
      if (shape.sparse) fail(which + ", between X and F, has a sparse output");
      Signal* t = new_signal(shape);
      tangent_of[{node.block, p}] = t;
      w.output(p, 0, &compiled.buffer({node.block, p, 0}));
      w.output(p, 1, t);
    }
    w.point(compiled.point());
    steps_.push_back({node.block, &b, &c});
  }
  result_ = tangent_of.at({f.block, f.port});
}

// Which elements of X each element of every signal between X and F may depend on, from the
// blocks' declared dependences; then J's pattern and the colouring of its columns.
void SignalJacobian::build_pattern(SparseMatrix& j) {
  const Index rows = j.rows(), cols = j.cols();
  if (!result_) {  // 0, or the identity
    std::vector<Eigen::Triplet<double, int>> entries;
    if (identity_)
      for (Index k = 0; k < cols; ++k) entries.emplace_back(static_cast<int>(k), static_cast<int>(k), 1.0);
    j.resize(rows, cols);
    j.setFromTriplets(entries.begin(), entries.end());
    j.makeCompressed();
    return;
  }
  CompiledDiagram& compiled = *diagram_;
  const Diagram& d = compiled.diagram();
  const SignalRef x = *d.block(self_).inputs[1], f = *d.block(self_).inputs[0];
  std::map<std::pair<int, int>, RowPattern> of;
  of[{x.block, x.port}] = identity_pattern(cols);
  const double budget = std::min(limits::sparse_nonzeros, 0.5 * static_cast<double>(rows) * static_cast<double>(cols) + static_cast<double>(rows));
  double total = 0;
  std::vector<std::vector<Index>> gathered;
  std::vector<Index> scratch;
  for (const Step& step : steps_) {
    const DiagramBlock& e = d.block(step.id);
    const Context& c = compiled.context(step.id);
    for (int p = 0; p < e.block->output_count(); ++p) {
      gathered.assign(static_cast<size_t>(compiled.shape({step.id, p, 0}).size()), {});
      for (int u = 0; u < e.block->input_count(); ++u) {
        auto source = of.find({e.inputs[u]->block, e.inputs[u]->port});
        if (source == of.end() || e.inputs[u]->order != 0 || e.block->feedthrough(u) != Feedthrough::direct) continue;
        if (!gather_dependence(*e.block, c, PortRef::output(OutputPort{p}), PortRef::input(InputPort{u}), source->second, gathered, total, budget, scratch))
          throw std::runtime_error("jacobian(F, X): J (" + std::to_string(rows) + "x" + std::to_string(cols) + ") would be too full for a sparse matrix: " +
                                   compiled.describe_block(step.id) + " may make every element depend on every element of X");
      }
      RowPattern& pattern = of[{step.id, p}];
      for (auto& row : gathered) pattern.append_row(row);
    }
  }
  coloured_ = colour_pattern(of.at({f.block, f.port}), cols);
  j = coloured_.shape;
}

void SignalJacobian::output(const Context& c) {
  if (c.output_shape(j_).sparse) {
    if (!result_) return;  // 0, or the identity: fixed in prepare()
    double* values = c.out_sparse(j_).valuePtr();
    auto seed = seed_->value();
    for (int k = 0; k < coloured_.colours(); ++k) {
      for (Index column : coloured_.columns[static_cast<size_t>(k)]) seed(column) = 1;
      for (const Step& s : steps_) s.block->output_derivative(*s.tangent, 1);
      for (const auto& [row, value] : coloured_.entries[static_cast<size_t>(k)]) values[value] = result_->value()(row);
      for (Index column : coloured_.columns[static_cast<size_t>(k)]) seed(column) = 0;
    }
    return;
  }
  auto j = c.out(j_);
  if (identity_ || !result_) {
    j.setZero();
    if (identity_) j.diagonal().setOnes();
    return;
  }
  auto seed = seed_->value();
  seed.setZero();
  for (Index k = 0; k < seed.size(); ++k) {
    seed(k) = 1;
    for (const Step& s : steps_) s.block->output_derivative(*s.tangent, 1);
    j.col(k) = result_->value().reshaped();
    seed(k) = 0;
  }
}

}  // namespace terminus
