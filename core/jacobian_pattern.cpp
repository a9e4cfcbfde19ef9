// The Jacobian's sparsity pattern of the diagram's implicit system, from its blocks' declared
// dependences (Block::dependence), and the colouring of its columns (core/sparsity.hpp).
#include "core/diagram_implicit_system.hpp"
#include "core/diagram_implicit_system_parts.hpp"
#include "core/limits.hpp"

#include <algorithm>

namespace terminus {

const RowPattern* DiagramImplicitSystem::jacobian_pattern() const { return parts_->patterned ? &parts_->pattern : nullptr; }
int DiagramImplicitSystem::jacobian_colours() const { return parts_->coloured.colours(); }

// Which unknowns each state-dependent signal, each dx/dt and each constraint may depend on,
// propagated through the tangent steps by the blocks' declared dependences; then the
// colouring. Given up (J stays dense) where the pattern would be over a tenth full.
void DiagramImplicitSystem::build_pattern() {
  Parts& im = *parts_;
  im.patterned = false;
  const Diagram& diagram = diagram_.diagram();
  const Index n = state_size(), size = n + im.size;
  // At most a tenth full, and within the machine's memory (about 64 bytes an entry while the
  // rows are gathered, compressed and made a matrix): past either, J stays dense, whose own
  // memory radau5 checks before it is taken.
  const double budget = std::min(0.1 * static_cast<double>(size) * static_cast<double>(size) + static_cast<double>(size),
                                 limits::available_memory() / 64);
  double total = 0;
  std::map<std::pair<int, int>, RowPattern> of;  // (block, output port) -> its elements' unknowns
  std::vector<std::vector<Index>> rows;          // the result being gathered
  std::vector<Index> all;
  auto gather = [&](const Block& b, const Context& c, PortRef result, PortRef argument, const RowPattern& p) {
    return gather_dependence(b, c, result, argument, p, rows, total, budget, all);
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
      of[{step.block, 0}] = identity_pattern(r.size, n + r.offset);
      continue;
    }
    std::vector<std::pair<Index, RowPattern>> states;  // each state's offset in x, and itself as an argument
    for (int k = 0, offset = static_cast<int>(diagram_.state_offset(step.block)); step.stateful && k < b.state_count(); ++k) {
      const Index count = c.state(StatePort{k}).size();
      states.emplace_back(offset, identity_pattern(count, offset));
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
      states.emplace_back(offset, identity_pattern(count, offset));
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
  // J's rows: each dx_i/dt with its diagonal, then each constraint (e - phi(w), r - M z, g).
  RowPattern pattern;
  std::vector<Index> row;
  for (Index i = 0; i < n; ++i) {
    row = state_rows[static_cast<size_t>(i)].columns;
    row.push_back(i);
    pattern.append_row(row);
  }
  for (const Parts::Coordinates& r : im.coordinates) {
    const SignalRef in = *diagram.block(r.block).inputs[static_cast<size_t>(r.input_port)];
    auto source = of.find({in.block, in.port});
    // A linear solve's row (i, c) of r - M z: z's (j, c) wherever M(i, j) may be nonzero.
    std::vector<std::vector<Index>> m_rows;
    const Index z_rows = r.output->shape.rows;
    const bool solve = r.kind == Parts::Kind::linear_solve;
    if (solve) {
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
      if (solve)
        for (Index j : m_rows[static_cast<size_t>(k % z_rows)]) row.push_back(n + r.offset + j + z_rows * (k / z_rows));
      pattern.append_row(row);
    }
  }
  if (static_cast<double>(pattern.nonzeros()) > budget) return;

  im.coloured = colour_pattern(pattern, size);
  im.pattern = std::move(pattern);
  im.column.setZero(size);
  im.patterned = true;
}

}  // namespace terminus
