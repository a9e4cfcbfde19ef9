// The diagram's implicit system: square-root coordinates for the activations that are not
// Lipschitz at 0, and the exact Jacobian of dx/dt and of the coordinates' constraints,
// assembled column by column from the blocks' tangent rules.
#include "core/diagram_implicit_system.hpp"

#include "core/context_wiring.hpp"
#include "core/error.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <map>
#include <tuple>

namespace terminus {

struct DiagramImplicitSystem::Parts {
  // An activation solved for in its square-root coordinates: its output is S(phi(w)).
  // Or a linear solve's output z taken as unknowns (map == nullptr): r - M z = 0.
  struct Coordinates {
    const SquareRootCoordinates* map;
    const Signal* input;          // e
    Signal* output;               // S(phi(w))
    const Signal* input_tangent;  // de along the current direction
    Signal* output_tangent;
    Index offset = 0, size = 0;   // its unknowns in w
    int block = -1;
    int node = -1;                // its place in the derivative schedule
    const Signal* matrix = nullptr;  // M, for a linear solve
    Matrix scratch;                  // M dz, in a sweep
  };
  // A node of dx/dt that depends on the state, in evaluation order.
  struct TangentStep {
    int block;
    int coordinates = -1;  // index into `coordinates`, or -1
    bool stateful = false;
    Context* tangent = nullptr;
  };
  std::vector<Coordinates> coordinates;
  std::vector<TangentStep> steps;
  std::vector<std::pair<int, Context*>> stateful;
  std::deque<Context> contexts;
  std::vector<std::unique_ptr<Signal>> storage;
  std::map<std::tuple<int, int, int>, Signal*> tangent_of;  // (block, port, order) -> its tangent
  EvaluationPoint point;  // state: the direction; state_derivative: the Jacobian's column
  Vector direction;
  Index size = 0;  // of w
  bool exact = true;
  std::string note;
  // J's sparsity (build_pattern), its columns' colours and, per colour, its unknowns and the
  // entries (row, index into the values) that its sweep gives.
  bool patterned = false;
  RowPattern pattern;
  SparseMatrix shape;
  int colours = 0;
  std::vector<std::vector<Index>> colour_unknowns;
  std::vector<std::vector<std::pair<Index, Index>>> colour_entries;
  std::vector<char> w_marked;  // [q]: w_q is in the current sweep's direction
  Vector column;

  Signal* new_signal(const Shape& s) {
    storage.push_back(std::make_unique<Signal>());
    storage.back()->allocate(s);
    return storage.back().get();
  }
};

DiagramImplicitSystem::DiagramImplicitSystem(CompiledDiagram& diagram) : diagram_(diagram) { build(); }
DiagramImplicitSystem::~DiagramImplicitSystem() = default;

Index DiagramImplicitSystem::coordinate_size() const { return parts_->size; }

int DiagramImplicitSystem::index(Index i) const {
  if (i < state_size()) return 1;
  for (const Parts::Coordinates& r : parts_->coordinates)
    if (i - state_size() < r.offset + r.size) return r.map ? 2 : 1;
  return 2;
}
bool DiagramImplicitSystem::exact_jacobian() const { return parts_->exact; }
const std::string& DiagramImplicitSystem::jacobian_note() const { return parts_->note; }

int DiagramImplicitSystem::coordinate_owner(Index q) const {
  for (const Parts::Coordinates& r : parts_->coordinates)
    if (q >= r.offset && q < r.offset + r.size) return r.block;
  return -1;
}

std::string DiagramImplicitSystem::jacobian_method() const {
  std::string method = parts_->exact ? "exact" : "finite differences: " + parts_->note;
  if (!kept_.empty()) method += "; in their own coordinates (index 3 at 0): " + kept_;
  return method;
}

// Coordinates for each non-Lipschitz activation that dx/dt needs (but those kept in their
// own), and tangent contexts for every node that depends on the state.
void DiagramImplicitSystem::build() {
  parts_ = std::make_unique<Parts>();
  Parts& im = *parts_;
  const Diagram& diagram = diagram_.diagram();
  const auto& schedule = diagram_.derivative_schedule();
  const int nodes = static_cast<int>(schedule.size());

  auto not_exact = [&](const std::string& why) {
    if (im.exact) im.note = why;
    im.exact = false;
  };
  std::map<int, int> highest_order;  // per block, among the nodes dx/dt needs
  for (const auto& s : schedule) highest_order[s.block_id] = std::max(highest_order[s.block_id], s.order);
  std::map<std::pair<int, int>, bool> state_dependent;
  for (const auto& s : schedule) state_dependent[{s.block_id, s.order}] = !s.time_only;
  auto buffer = [&](SignalRef r) { return &diagram_.buffer(r); };

  std::vector<int> coordinates_of(nodes, -1);
  singular_.clear();
  for (int i = 0; i < nodes; ++i) {
    const auto& s = schedule[i];
    if (s.time_only) continue;
    const DiagramBlock& e = diagram.block(s.block_id);
    Block& b = *e.block;
    if (s.order > 0) {
      not_exact("der() of " + diagram_.describe_block(s.block_id) + ", which depends on the state, has no tangent rule");
      continue;
    }
    for (int p = 0; p < b.output_count(); ++p)
      if (diagram_.shape({s.block_id, p, 0}).sparse)
        not_exact(diagram_.describe_block(s.block_id) + " has a sparse output that depends on the state");
    const SquareRootCoordinates* map = b.square_root_coordinates();
    const bool own = std::find(own_coordinates_.begin(), own_coordinates_.end(), s.block_id) != own_coordinates_.end();
    if (map && highest_order[s.block_id] > 0) singular_ += (singular_.empty() ? "" : ", ") + diagram_.describe_block(s.block_id);
    auto add_unknowns = [&](const SquareRootCoordinates* with, SignalRef input, const Signal* matrix) {
      Parts::Coordinates r{with, buffer(input), buffer({s.block_id, 0, 0}), nullptr, nullptr};
      r.matrix = matrix;
      r.offset = im.size;
      r.size = r.output->shape.size();
      r.block = s.block_id;
      r.node = i;
      im.size += r.size;
      coordinates_of[i] = static_cast<int>(im.coordinates.size());
      im.coordinates.push_back(r);
    };
    Block::LinearSystemInputs ls;
    if (map && !own && b.input_count() == 1 && b.output_count() == 1 && highest_order[s.block_id] == 0) {
      add_unknowns(map, *e.inputs[0], nullptr);
    } else if (!own && b.linear_system(ls) && highest_order[s.block_id] == 0 && diagram_.shape(*e.inputs[ls.matrix.index]).sparse &&
               !state_dependent[{e.inputs[ls.matrix.index]->block, e.inputs[ls.matrix.index]->order}]) {
      // Only for a sparse M: with a dense one J is dense either way, and the unknowns z
      // cost steps (the seed network: 3,803 steps against 889).
      add_unknowns(nullptr, *e.inputs[ls.rhs.index], buffer(*e.inputs[ls.matrix.index]));
    } else if (b.state_count() > 0) {
      if (!b.has_tangent_rule()) not_exact(diagram_.describe_block(s.block_id) + " has no tangent rule");
    } else if (b.derivative_order() < 1 || b.depends_on_time()) {
      not_exact(diagram_.describe_block(s.block_id) +
                (b.depends_on_time() ? " depends on t as well as on the state" : " has no derivative rule"));
    }
  }
  if (!im.exact) return;

  // Tangent signals for every state-dependent output, and a zero one for each other input.
  for (const auto& s : schedule)
    if (!s.time_only)
      for (int p = 0; p < diagram.block(s.block_id).block->output_count(); ++p)
        im.tangent_of[{s.block_id, p, 0}] = im.new_signal(diagram_.shape({s.block_id, p, 0}));
  std::map<std::tuple<int, int, int>, Signal*> zeros;
  auto tangent_input = [&](SignalRef in, bool& zero) -> Signal* {
    zero = !state_dependent.count({in.block, in.order}) || !state_dependent[{in.block, in.order}];
    if (!zero) return im.tangent_of.at({in.block, in.port, in.order});
    Signal*& z = zeros[{in.block, in.port, in.order}];
    if (!z) z = im.new_signal(diagram_.shape(in));
    return z;
  };

  for (int i = 0; i < nodes; ++i) {
    const auto& s = schedule[i];
    if (s.time_only) continue;
    const DiagramBlock& e = diagram.block(s.block_id);
    Block& b = *e.block;
    Parts::TangentStep ts{s.block_id, coordinates_of[i], b.state_count() > 0, nullptr};
    if (ts.coordinates >= 0) {
      Parts::Coordinates& r = im.coordinates[ts.coordinates];
      bool zero = false;
      Block::LinearSystemInputs ls;
      r.input_tangent = tangent_input(*e.inputs[r.map || !b.linear_system(ls) ? 0 : ls.rhs.index], zero);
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
        w.input(u, 0, buffer(in), false);
        w.input(u, 1, t, zero);
      }
    }
    for (int p = 0; p < b.output_count(); ++p) {
      Signal* t = im.tangent_of.at({s.block_id, p, 0});
      if (ts.stateful) {
        w.output(p, 0, t);
      } else {
        w.output(p, 0, buffer({s.block_id, p, 0}));
        w.output(p, 1, t);
      }
    }
    if (ts.stateful) {
      w.point(&im.point);
      w.states_like(diagram_.context(s.block_id));
      im.stateful.push_back({s.block_id, &c});
    } else {
      w.point(diagram_.point());
    }
    ts.tangent = &c;
    im.steps.push_back(ts);
  }
  im.direction.setZero(diagram_.state_size());
  im.w_marked.assign(static_cast<size_t>(im.size), 0);
  build_pattern();
}

const RowPattern* DiagramImplicitSystem::jacobian_pattern() const { return parts_->patterned ? &parts_->pattern : nullptr; }
int DiagramImplicitSystem::jacobian_colours() const { return parts_->colours; }

// Which unknowns each state-dependent signal, each dx/dt and each constraint may depend on,
// propagated through the tangent steps by the blocks' declared dependences; then the
// colouring. Given up (J stays dense) where the pattern would be over a tenth full.
void DiagramImplicitSystem::build_pattern() {
  Parts& im = *parts_;
  im.patterned = false;
  const Diagram& diagram = diagram_.diagram();
  const Index n = state_size(), size = n + im.size;
  const double budget = 0.1 * static_cast<double>(size) * static_cast<double>(size) + static_cast<double>(size);
  double total = 0;
  std::map<std::pair<int, int>, RowPattern> of;  // (block, output port) -> its elements' unknowns
  std::vector<std::vector<Index>> rows;          // the result being gathered
  std::vector<Index> all;
  auto identity = [](Index count, Index first) {
    RowPattern p;
    std::vector<Index> one;
    for (Index i = 0; i < count; ++i) {
      one.push_back(first + i);
      p.append_row(one);
    }
    return p;
  };
  // rows += what the result depends on through `d` on an argument whose pattern is p.
  auto gather = [&](const Block& b, const Context& c, PortRef result, PortRef argument, const RowPattern& p) {
    const Index r = static_cast<Index>(rows.size()), a = p.rows();
    Dependence d = b.dependence(c, result, argument);
    if (d == Dependence::elementwise && a != 1 && a != r) d = Dependence::all;
    if (d == Dependence::none) return true;
    if (d == Dependence::elementwise) {
      for (Index i = 0; i < r; ++i) rows[static_cast<size_t>(i)].insert(rows[static_cast<size_t>(i)].end(), p.begin(a == 1 ? 0 : i), p.end(a == 1 ? 0 : i));
      return true;
    }
    if (d == Dependence::pattern) {
      std::vector<std::vector<Index>> map;
      b.dependence_pattern(c, result, argument, map);
      if (static_cast<Index>(map.size()) != r) return false;
      for (Index i = 0; i < r; ++i)
        for (Index j : map[static_cast<size_t>(i)]) {
          if (j < 0 || j >= a) return false;
          rows[static_cast<size_t>(i)].insert(rows[static_cast<size_t>(i)].end(), p.begin(j), p.end(j));
        }
      return true;
    }
    all.assign(p.columns.begin(), p.columns.end());
    std::sort(all.begin(), all.end());
    all.erase(std::unique(all.begin(), all.end()), all.end());
    total += static_cast<double>(r) * static_cast<double>(all.size());
    if (total > budget) return false;
    for (auto& row : rows) row.insert(row.end(), all.begin(), all.end());
    return true;
  };
  auto finish = [&](RowPattern& p) {
    for (auto& row : rows) {
      total += static_cast<double>(row.size());
      p.append_row(row);
    }
    return total <= budget;
  };
  auto inputs = [&](const DiagramBlock& e, const Context& c, PortRef result) {
    for (int u = 0; u < e.block->input_count(); ++u) {
      const SignalRef in = *e.inputs[static_cast<size_t>(u)];
      auto source = of.find({in.block, in.port});
      if (in.order != 0 || source == of.end()) continue;  // a zero tangent
      if (!gather(*e.block, c, result, PortRef{PortRef::Kind::input, u}, source->second)) return false;
    }
    return true;
  };
  std::vector<RowPattern> state_rows(static_cast<size_t>(n));  // dx_i/dt, one row each
  for (const Parts::TangentStep& step : im.steps) {
    const DiagramBlock& e = diagram.block(step.block);
    const Block& b = *e.block;
    const Context& c = diagram_.context(step.block);
    if (step.coordinates >= 0) {
      const Parts::Coordinates& r = im.coordinates[static_cast<size_t>(step.coordinates)];
      of[{step.block, 0}] = identity(r.size, n + r.offset);
      continue;
    }
    std::vector<std::pair<Index, RowPattern>> states;  // each state's offset in x, and itself as an argument
    for (int k = 0, offset = static_cast<int>(diagram_.state_offset(step.block)); step.stateful && k < b.state_count(); ++k) {
      const Index count = c.state(StatePort{k}).size();
      states.emplace_back(offset, identity(count, offset));
      offset += static_cast<int>(count);
    }
    for (int p = 0; p < b.output_count(); ++p) {
      const PortRef result{PortRef::Kind::output, p};
      rows.assign(static_cast<size_t>(diagram_.shape({step.block, p, 0}).size()), {});
      if (!inputs(e, c, result)) return;
      for (int k = 0; k < static_cast<int>(states.size()); ++k)
        if (!gather(b, c, result, PortRef{PortRef::Kind::state, k}, states[static_cast<size_t>(k)].second)) return;
      if (!finish(of[{step.block, p}])) return;
    }
  }
  // dx/dt of each stateful block, once every signal it reads has its pattern.
  for (const auto& [block, tangent] : im.stateful) {
    const DiagramBlock& e = diagram.block(block);
    const Block& b = *e.block;
    const Context& c = diagram_.context(block);
    std::vector<std::pair<Index, RowPattern>> states;
    for (int k = 0, offset = static_cast<int>(diagram_.state_offset(block)); k < b.state_count(); ++k) {
      const Index count = c.state(StatePort{k}).size();
      states.emplace_back(offset, identity(count, offset));
      offset += static_cast<int>(count);
    }
    for (int k = 0; k < static_cast<int>(states.size()); ++k) {
      const PortRef result{PortRef::Kind::state, k};
      rows.assign(static_cast<size_t>(states[static_cast<size_t>(k)].second.rows()), {});
      if (!inputs(e, c, result)) return;
      for (int q = 0; q < static_cast<int>(states.size()); ++q)
        if (!gather(b, c, result, PortRef{PortRef::Kind::state, q}, states[static_cast<size_t>(q)].second)) return;
      RowPattern own;
      if (!finish(own)) return;
      for (Index i = 0; i < own.rows(); ++i)
        state_rows[static_cast<size_t>(states[static_cast<size_t>(k)].first + i)].columns.assign(own.begin(i), own.end(i));
    }
  }
  // J's rows: each dx_i/dt with its diagonal, then each constraint e_q(x) - phi(w_q).
  RowPattern pattern;
  std::vector<Index> row;
  for (Index i = 0; i < n; ++i) {
    row = state_rows[static_cast<size_t>(i)].columns;
    row.push_back(i);
    pattern.append_row(row);
  }
  for (const Parts::Coordinates& r : im.coordinates) {
    Block::LinearSystemInputs ls;
    const DiagramBlock& e = diagram.block(r.block);
    const SignalRef in = *e.inputs[r.map || !e.block->linear_system(ls) ? 0 : ls.rhs.index];
    auto source = of.find({in.block, in.port});
    // A linear solve's row (i, c) of r - M z: z's (j, c) wherever M(i, j) may be nonzero.
    std::vector<std::vector<Index>> m_rows;
    const Index z_rows = r.output->dense.rows();
    if (!r.map) {
      m_rows.resize(static_cast<size_t>(z_rows));
      if (r.matrix->shape.sparse) {
        const SparseMatrix& a = r.matrix->sparse;
        for (Index j = 0; j < a.outerSize(); ++j)
          for (SparseMatrix::InnerIterator it(a, j); it; ++it) m_rows[static_cast<size_t>(it.row())].push_back(j);
      } else {
        total += static_cast<double>(z_rows) * static_cast<double>(z_rows);
        if (total > budget) return;
        for (auto& mr : m_rows)
          for (Index j = 0; j < z_rows; ++j) mr.push_back(j);
      }
    }
    for (Index k = 0; k < r.size; ++k) {
      if (source != of.end()) row.assign(source->second.begin(k), source->second.end(k));
      row.push_back(n + r.offset + k);
      if (!r.map)
        for (Index j : m_rows[static_cast<size_t>(k % z_rows)]) row.push_back(n + r.offset + j + z_rows * (k / z_rows));
      pattern.append_row(row);
    }
  }
  if (static_cast<double>(pattern.nonzeros()) > budget) return;

  std::vector<int> colour;
  im.colours = colour_columns(pattern, size, colour);
  im.colour_unknowns.assign(static_cast<size_t>(im.colours), {});
  for (Index c = 0; c < size; ++c) im.colour_unknowns[static_cast<size_t>(colour[static_cast<size_t>(c)])].push_back(c);
  std::vector<Eigen::Triplet<double, int>> entries;
  entries.reserve(static_cast<size_t>(pattern.nonzeros()));
  for (Index r = 0; r < pattern.rows(); ++r)
    for (const Index* c = pattern.begin(r); c != pattern.end(r); ++c) entries.emplace_back(static_cast<int>(r), static_cast<int>(*c), 0.0);
  im.shape.resize(size, size);
  im.shape.setFromTriplets(entries.begin(), entries.end());
  im.shape.makeCompressed();
  im.colour_entries.assign(static_cast<size_t>(im.colours), {});
  for (Index c = 0; c < size; ++c)
    for (Index k = im.shape.outerIndexPtr()[c]; k < im.shape.outerIndexPtr()[c + 1]; ++k)
      im.colour_entries[static_cast<size_t>(colour[static_cast<size_t>(c)])].emplace_back(im.shape.innerIndexPtr()[k], k);
  im.pattern = std::move(pattern);
  im.column.setZero(size);
  im.patterned = true;
}

// A coordinate whose activation reaches dx/dt only through a further integration has
// (dg/dx)(df/dw) = 0: where w = 0 its constraint is then of index 3, and Newton fails.
// Such activations stay in their own coordinates.
ImplicitSystem::Cost DiagramImplicitSystem::start(double t, const Vector& x, Vector& y, Vector& f, Jacobian& j) {
  auto choose_form = [&] {
    j.sparse = j.chooses_sparse(size(), parts_->patterned);
    j.colours = j.sparse ? parts_->colours : 0;
    if (j.sparse) j.values = parts_->shape;
    if (j.sparse) j.dense.resize(0, 0);
  };
  Cost cost{1, 0};
  consistent_point(t, x, y, f);
  choose_form();
  cost += jacobian(t, y, f, j);
  std::vector<int> kept;
  for (Index q = 0; q < coordinate_size(); ++q) {
    if (index(state_size() + q) != 2 || coupled(q, j)) continue;
    const int b = coordinate_owner(q);
    if (std::find(kept.begin(), kept.end(), b) == kept.end()) kept.push_back(b);
  }
  if (kept.empty()) return cost;
  for (int b : kept) {
    own_coordinates_.push_back(b);
    kept_ += (kept_.empty() ? "" : ", ") + diagram_.describe_block(b);
  }
  build();
  consistent_point(t, x, y, f);
  cost += Cost{1, 0};
  choose_form();
  cost += jacobian(t, y, f, j);
  return cost;
}

// Whether coordinate q's constraint reaches dx/dt and back: (dg_q/dx)(df/dw_q) nonzero, to the
// accuracy of a differenced Jacobian; or w_q reaches a linear solve's constraint r - M z = 0
// (z = M^-1 r(w) is then part of dx/dt at once, and eliminating z would show it) while g_q
// depends on x.
bool DiagramImplicitSystem::coupled(Index q, const Jacobian& j) const {
  const Index n = state_size();
  bool reaches_solve = false;
  for (Index r = n; r < size(); ++r)
    if (index(r) == 1 && j(r, n + q) != 0.0) reaches_solve = true;
  double dot = 0, row_norm = 0, column_norm = 0;
  if (j.sparse) {
    for (SparseMatrix::InnerIterator it(j.values, n + q); it; ++it)
      if (it.row() < n) {
        dot += j.values.coeff(n + q, it.row()) * it.value();
        column_norm += it.value() * it.value();
      }
    for (const Index* c = parts_->pattern.begin(n + q); c != parts_->pattern.end(n + q); ++c)
      if (*c < n) row_norm += j.values.coeff(n + q, *c) * j.values.coeff(n + q, *c);
  } else {
    const auto row = j.dense.row(n + q).head(n);
    const auto column = j.dense.col(n + q).head(n);
    dot = row.dot(column);
    row_norm = row.squaredNorm();
    column_norm = column.squaredNorm();
  }
  return std::abs(dot) > 1e-7 * std::sqrt(row_norm) * std::sqrt(column_norm) || (reaches_solve && row_norm > 0);
}

void DiagramImplicitSystem::consistent_point(double t, const Vector& x, Vector& y, Vector& f) {
  const Index n = state_size();
  y.resize(size());
  f.resize(size());
  diagram_.evaluate_derivatives(t, x.data(), f.data());
  consistent_evaluation_ = diagram_.evaluation_count();
  if (!f.head(n).allFinite()) diagram_.non_finite_fault(t);
  y.head(n) = x;
  for (const Parts::Coordinates& r : parts_->coordinates)
    for (Index k = 0; k < r.size; ++k) y[n + r.offset + k] = r.map ? r.map->inverse(r.input->dense(k)) : r.output->dense(k);
  f.tail(coordinate_size()).setZero();
}

// dx/dt with the activations in coordinates taking S(phi(w)), and g = e(x) - phi(w).
void DiagramImplicitSystem::residual(double t, const Vector& y, Vector& f) {
  const Index n = state_size();
  const double* w = y.data() + n;
  diagram_.begin_derivatives(t, y.data(), f.data());
  int from = diagram_.time_only_node_count();
  for (const Parts::Coordinates& r : parts_->coordinates) {
    diagram_.run_derivative_nodes(from, r.node);
    for (Index k = 0; k < r.size; ++k) r.output->dense(k) = r.map ? r.map->smooth(w[r.offset + k]) : w[r.offset + k];
    from = r.node + 1;
  }
  diagram_.run_derivative_nodes(from, diagram_.derivative_node_count());
  diagram_.end_derivatives();
  for (const Parts::Coordinates& r : parts_->coordinates) {
    if (r.map) {
      for (Index k = 0; k < r.size; ++k) f[n + r.offset + k] = r.input->dense(k) - r.map->phi(w[r.offset + k]);
      continue;
    }
    Eigen::Map<Matrix> g(f.data() + n + r.offset, r.output->dense.rows(), r.output->dense.cols());
    g = r.input->dense;
    if (r.matrix->shape.sparse) g.noalias() -= r.matrix->sparse * r.output->dense;
    else g.noalias() -= r.matrix->dense * r.output->dense;
  }
  if (!f.allFinite()) diagram_.non_finite_fault(t);
}

void DiagramImplicitSystem::coordinate_slopes(const Vector& y, Vector& slopes) {
  const double* w = y.data() + state_size();
  slopes.resize(coordinate_size());
  for (const Parts::Coordinates& r : parts_->coordinates)
    for (Index k = 0; k < r.size; ++k) slopes[r.offset + k] = r.map ? -r.map->dphi(w[r.offset + k]) : 0.0;
}

ImplicitSystem::Cost DiagramImplicitSystem::jacobian(double t, const Vector& y, const Vector& f, Jacobian& j) {
  if (!parts_->exact) return difference_jacobian(t, y, f, j.dense);
  // The tangents read the signals of the consistent point; an observer that evaluated the
  // diagram since (a log point inside the last step) left others, which are restored first,
  // so that what is logged never changes the Jacobian.
  Cost cost{0, 1};
  if (diagram_.evaluation_count() != consistent_evaluation_) {
    restore_.resize(state_size());
    diagram_.evaluate_derivatives(t, y.data(), restore_.data());
    consistent_evaluation_ = diagram_.evaluation_count();
    cost.evaluations = 1;
  }
  if (j.sparse) coloured_jacobian(y.data() + state_size(), j.values);
  else tangent_jacobian(y.data() + state_size(), j.dense);
  return cost;
}

// One tangent sweep of d(xdot, g) along the direction that is 1 at `unknowns` (of x and of w)
// and 0 elsewhere, at the last evaluation's x and at w, into out (size() entries).
void DiagramImplicitSystem::sweep(const double* w, const std::vector<Index>& unknowns, double* out) {
  Parts& im = *parts_;
  const Diagram& diagram = diagram_.diagram();
  const Index n = state_size();
  std::fill(out, out + size(), 0.0);
  for (Index u : unknowns)
    if (u < n) im.direction[u] = 1;
    else im.w_marked[static_cast<size_t>(u - n)] = 1;
  im.point.time = diagram_.point()->time;
  im.point.interrupt = diagram_.point()->interrupt;
  im.point.state = im.direction.data();
  im.point.state_derivative = out;
  int current = -1;
  try {
    for (const Parts::TangentStep& s : im.steps) {
      current = s.block;
      Block& b = *diagram.block(s.block).block;
      if (s.coordinates >= 0) {
        const Parts::Coordinates& r = im.coordinates[static_cast<size_t>(s.coordinates)];
        for (Index k = 0; k < r.size; ++k)
          r.output_tangent->dense(k) = !im.w_marked[static_cast<size_t>(r.offset + k)] ? 0.0 : r.map ? r.map->dsmooth(w[r.offset + k]) : 1.0;
      } else if (s.stateful) {
        b.output_tangent(diagram_.context(s.block), *s.tangent);
      } else {
        b.output_derivative(*s.tangent, 1);
      }
    }
    for (const auto& [block, tangent] : im.stateful) {
      current = block;
      diagram.block(block).block->state_derivative_tangent(diagram_.context(block), *tangent);
    }
  } catch (const BlockFault& e) {
    throw SimulationError(diagram_.point()->time, diagram_.describe_block(current) + ": " + e.what());
  }
  for (Parts::Coordinates& r : im.coordinates) {
    if (r.map) {
      for (Index k = 0; k < r.size; ++k)
        out[n + r.offset + k] = r.input_tangent->dense(k) - (im.w_marked[static_cast<size_t>(r.offset + k)] ? r.map->dphi(w[r.offset + k]) : 0.0);
      continue;
    }
    // d(r - M z) = dr - M dz, M not depending on the state
    if (r.matrix->shape.sparse) r.scratch.noalias() = r.matrix->sparse * r.output_tangent->dense;
    else r.scratch.noalias() = r.matrix->dense * r.output_tangent->dense;
    for (Index k = 0; k < r.size; ++k) out[n + r.offset + k] = r.input_tangent->dense(k) - r.scratch(k);
  }
  for (Index u : unknowns)
    if (u < n) im.direction[u] = 0;
    else im.w_marked[static_cast<size_t>(u - n)] = 0;
}

// J = d(xdot, g)/d(x, w), one sweep per column.
void DiagramImplicitSystem::tangent_jacobian(const double* w, Matrix& j) {
  const Index size = this->size();
  j.resize(size, size);
  std::vector<Index> one(1);
  for (Index column = 0; column < size; ++column) {
    diagram_.check_interrupt();
    one[0] = column;
    sweep(w, one, j.col(column).data());
  }
}

// J in its pattern, one sweep per colour: a column's entries are the sweep's in its rows,
// since no other column of its colour has an entry there.
void DiagramImplicitSystem::coloured_jacobian(const double* w, SparseMatrix& j) {
  Parts& im = *parts_;
  double* values = j.valuePtr();
  for (int k = 0; k < im.colours; ++k) {
    diagram_.check_interrupt();
    sweep(w, im.colour_unknowns[static_cast<size_t>(k)], im.column.data());
    for (const auto& [row, index] : im.colour_entries[static_cast<size_t>(k)]) values[index] = im.column[row];
  }
}

}  // namespace terminus
