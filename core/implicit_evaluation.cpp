// What implicit solvers need of a compiled diagram: square-root coordinates for the
// activations that are not Lipschitz at 0, and the exact Jacobian of dx/dt (and of the
// coordinates' constraints), assembled column by column from the blocks' tangent rules.
#include "core/compiled_diagram.hpp"
#include "core/context_wiring.hpp"
#include "core/error.hpp"

#include <algorithm>
#include <deque>
#include <map>
#include <tuple>

namespace terminus {

struct CompiledDiagram::Implicit {
  // An activation solved for in square-root coordinates: its output is S(phi(w)).
  struct Regularised {
    const RegularisingMap* map;
    const Signal* input;          // e
    Signal* output;               // S(phi(w))
    const Signal* input_tangent;  // de along the current direction
    Signal* output_tangent;
    Index offset = 0, size = 0;   // its unknowns in w
    int block = -1;
  };
  // A node of dx/dt that depends on the state, in evaluation order.
  struct TangentStep {
    int block;
    int regularised = -1;  // index into `regularised`, or -1
    bool stateful = false;
    Context* tangent = nullptr;
  };
  std::vector<Regularised> regularised;
  std::vector<TangentStep> steps;
  std::vector<std::pair<int, Context*>> stateful;
  std::deque<Context> contexts;
  std::vector<std::unique_ptr<Signal>> storage;
  std::map<std::tuple<int, int, int>, Signal*> tangent_of;  // (block, port, order) -> its tangent
  EvaluationPoint point;  // state: the direction; state_derivative: the Jacobian's column
  Vector direction;
  const double* w = nullptr;
  Index algebraic = 0;
  bool exact = true;
  std::string note;
  std::vector<int> plain_blocks;  // non-Lipschitz activations left in their own coordinates

  Signal* new_signal(const Shape& s) {
    storage.push_back(std::make_unique<Signal>());
    storage.back()->allocate(s);
    return storage.back().get();
  }
};

CompiledDiagram::CompiledDiagram() = default;
CompiledDiagram::~CompiledDiagram() = default;

void CompiledDiagram::prepare_implicit(const std::vector<int>& plain_blocks) {
  if (implicit_ && implicit_->plain_blocks == plain_blocks) return;
  implicit_ = std::make_unique<Implicit>();
  Implicit& im = *implicit_;
  im.plain_blocks = plain_blocks;
  const int steps = static_cast<int>(derivative_steps_.size());
  for (Step& s : derivative_steps_) s.regularised = -1;

  auto not_exact = [&](const std::string& why) {
    if (im.exact) im.note = why;
    im.exact = false;
  };
  std::map<int, int> highest_order;  // per block, among the nodes dx/dt needs
  for (const Step& s : derivative_steps_) highest_order[s.block_id] = std::max(highest_order[s.block_id], s.order);
  std::map<std::pair<int, int>, bool> state_dependent;
  for (const Step& s : derivative_steps_) state_dependent[{s.block_id, s.order}] = !s.time_only;

  for (int i = 0; i < steps; ++i) {
    const Step& s = derivative_steps_[i];
    if (s.time_only) continue;
    const DiagramBlock& e = diagram_.block(s.block_id);
    Block& b = *e.block;
    if (s.order > 0) {
      not_exact("der() of " + describe_block(s.block_id) + ", which depends on the state, has no tangent rule");
      continue;
    }
    for (int p = 0; p < b.output_count(); ++p)
      if (signals_[s.block_id][p][0]->shape.sparse) not_exact(describe_block(s.block_id) + " has a sparse output that depends on the state");
    const RegularisingMap* map = b.regularising_map();
    const bool plain = std::find(plain_blocks.begin(), plain_blocks.end(), s.block_id) != plain_blocks.end();
    if (map && !plain && b.input_count() == 1 && b.output_count() == 1 && highest_order[s.block_id] == 0) {
      const SignalRef in = *e.inputs[0];
      Implicit::Regularised r{map, signals_[in.block][in.port][in.order], signals_[s.block_id][0][0], nullptr, nullptr};
      r.offset = im.algebraic;
      r.size = r.output->shape.size();
      r.block = s.block_id;
      im.algebraic += r.size;
      derivative_steps_[i].regularised = static_cast<int>(im.regularised.size());
      im.regularised.push_back(r);
    } else if (b.state_count() > 0) {
      if (!b.has_tangent_rule()) not_exact(describe_block(s.block_id) + " has no tangent rule");
    } else if (b.derivative_order() < 1 || b.depends_on_time()) {
      not_exact(describe_block(s.block_id) + (b.depends_on_time() ? " depends on t as well as on the state" : " has no derivative rule"));
    }
  }
  if (!im.exact) return;

  // Tangent signals for every state-dependent output, and a zero one for each other input.
  for (const Step& s : derivative_steps_)
    if (!s.time_only)
      for (int p = 0; p < diagram_.block(s.block_id).block->output_count(); ++p)
        im.tangent_of[{s.block_id, p, 0}] = im.new_signal(signals_[s.block_id][p][0]->shape);
  std::map<std::tuple<int, int, int>, Signal*> zeros;
  auto tangent_input = [&](SignalRef in, bool& zero) -> Signal* {
    zero = !state_dependent.count({in.block, in.order}) || !state_dependent[{in.block, in.order}];
    if (!zero) return im.tangent_of.at({in.block, in.port, in.order});
    Signal*& z = zeros[{in.block, in.port, in.order}];
    if (!z) z = im.new_signal(signals_[in.block][in.port][in.order]->shape);
    return z;
  };

  for (int i = 0; i < steps; ++i) {
    const Step& s = derivative_steps_[i];
    if (s.time_only) continue;
    const DiagramBlock& e = diagram_.block(s.block_id);
    Block& b = *e.block;
    Implicit::TangentStep ts{s.block_id, s.regularised, b.state_count() > 0, nullptr};
    if (ts.regularised >= 0) {
      Implicit::Regularised& r = im.regularised[ts.regularised];
      bool zero = false;
      r.input_tangent = tangent_input(*e.inputs[0], zero);
      r.output_tangent = im.tangent_of.at({s.block_id, 0, 0});
      im.steps.push_back(ts);
      continue;
    }
    Context& c = im.contexts.emplace_back();
    ContextWiring w(c);
    w.inputs(b.input_count());
    w.outputs(b.output_count());
    for (int u = 0; u < b.input_count(); ++u) {
      const SignalRef in = *e.inputs[u];
      bool zero = false;
      Signal* t = tangent_input(in, zero);
      if (ts.stateful) {
        w.input(u, 0, t, false);
      } else {
        w.input(u, 0, signals_[in.block][in.port][in.order], false);
        w.input(u, 1, t, zero);
      }
    }
    for (int p = 0; p < b.output_count(); ++p) {
      Signal* t = im.tangent_of.at({s.block_id, p, 0});
      if (ts.stateful) {
        w.output(p, 0, t);
      } else {
        w.output(p, 0, signals_[s.block_id][p][0]);
        w.output(p, 1, t);
      }
    }
    if (ts.stateful) {
      w.point(&im.point);
      w.states_like(contexts_[s.block_id]);
      im.stateful.push_back({s.block_id, &c});
    } else {
      w.point(&point_);
    }
    ts.tangent = &c;
    im.steps.push_back(ts);
  }
  im.direction.setZero(state_size_);
}

Index CompiledDiagram::algebraic_size() const { return implicit_ ? implicit_->algebraic : 0; }

int CompiledDiagram::algebraic_owner(Index q) const {
  for (const Implicit::Regularised& r : implicit_->regularised)
    if (q >= r.offset && q < r.offset + r.size) return r.block;
  return -1;
}
bool CompiledDiagram::exact_jacobian() const { return implicit_ && implicit_->exact; }
const std::string& CompiledDiagram::jacobian_note() const {
  static const std::string none = "prepare_implicit() was not called";
  return implicit_ ? implicit_->note : none;
}

void CompiledDiagram::algebraic_start(double* w) const {
  for (const Implicit::Regularised& r : implicit_->regularised)
    for (Index k = 0; k < r.size; ++k) w[r.offset + k] = r.map->inverse(r.input->dense(k));
}

void CompiledDiagram::algebraic_slopes(const double* w, double* slopes) const {
  for (const Implicit::Regularised& r : implicit_->regularised)
    for (Index k = 0; k < r.size; ++k) slopes[r.offset + k] = -r.map->dphi(w[r.offset + k]);
}

void CompiledDiagram::regularised_output(int regularised, const double* w) {
  const Implicit::Regularised& r = implicit_->regularised[regularised];
  for (Index k = 0; k < r.size; ++k) r.output->dense(k) = r.map->smooth(w[r.offset + k]);
}

void CompiledDiagram::evaluate_implicit(double t, const double* x, const double* w, double* xdot, double* g) {
  point_.time = t;
  point_.state = x;
  point_.state_derivative = xdot;
  compute_derivatives(w);
  for (const Implicit::Regularised& r : implicit_->regularised)
    for (Index k = 0; k < r.size; ++k) g[r.offset + k] = r.input->dense(k) - r.map->phi(w[r.offset + k]);
}

void CompiledDiagram::jacobian(const double* w, Matrix& j) {
  Implicit& im = *implicit_;
  im.w = w;
  const Index n = state_size_, size = n + im.algebraic;
  j.resize(size, size);
  im.point.time = point_.time;
  int current = -1;
  try {
    for (Index column = 0; column < size; ++column) {
      im.direction.setZero();
      if (column < n) im.direction[column] = 1;
      const Index dw = column - n;  // the direction's unknown in w, if it is one
      im.point.state = im.direction.data();
      im.point.state_derivative = j.col(column).data();
      for (const Implicit::TangentStep& s : im.steps) {
        current = s.block;
        Block& b = *diagram_.block(s.block).block;
        if (s.regularised >= 0) {
          const Implicit::Regularised& r = im.regularised[s.regularised];
          r.output_tangent->dense.setZero();
          if (dw >= r.offset && dw < r.offset + r.size) r.output_tangent->dense(dw - r.offset) = r.map->dsmooth(im.w[dw]);
        } else if (s.stateful) {
          b.output_tangent(contexts_[s.block], *s.tangent);
        } else {
          b.output_derivative(*s.tangent, 1);
        }
      }
      for (const auto& [block, tangent] : im.stateful) {
        current = block;
        diagram_.block(block).block->state_derivative_tangent(contexts_[block], *tangent);
      }
      for (const Implicit::Regularised& r : im.regularised)
        for (Index k = 0; k < r.size; ++k)
          j(n + r.offset + k, column) = r.input_tangent->dense(k) - (dw == r.offset + k ? r.map->dphi(im.w[dw]) : 0.0);
    }
  } catch (const BlockFault& e) {
    throw SimulationError(point_.time, describe_block(current) + ": " + e.what());
  }
}

}  // namespace terminus
