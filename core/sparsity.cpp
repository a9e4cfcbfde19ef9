#include "core/sparsity.hpp"

#include <algorithm>

namespace terminus {

void RowPattern::append_row(std::vector<Index>& cols) {
  std::sort(cols.begin(), cols.end());
  cols.erase(std::unique(cols.begin(), cols.end()), cols.end());
  columns.insert(columns.end(), cols.begin(), cols.end());
  start.push_back(static_cast<Index>(columns.size()));
  cols.clear();
}

Index value_index(const SparseMatrix& m, Index row, Index column) {
  const int* first = m.innerIndexPtr() + m.outerIndexPtr()[column];
  const int* last = m.innerIndexPtr() + m.outerIndexPtr()[column + 1];
  return std::lower_bound(first, last, static_cast<int>(row)) - m.innerIndexPtr();
}

int colour_columns(const RowPattern& pattern, Index columns, std::vector<int>& colour) {
  // The rows of each column (the pattern transposed), to find a column's neighbours.
  std::vector<Index> count(static_cast<size_t>(columns) + 1, 0);
  for (Index c : pattern.columns) ++count[static_cast<size_t>(c) + 1];
  for (size_t c = 1; c < count.size(); ++c) count[c] += count[c - 1];
  std::vector<Index> rows(pattern.columns.size()), fill(count.begin(), count.end() - 1);
  for (Index r = 0; r < pattern.rows(); ++r)
    for (const Index* c = pattern.begin(r); c != pattern.end(r); ++c) rows[static_cast<size_t>(fill[static_cast<size_t>(*c)]++)] = r;

  colour.assign(static_cast<size_t>(columns), -1);
  std::vector<Index> used_by;  // [colour]: the last column that found it taken by a neighbour
  int colours = 0;
  for (Index c = 0; c < columns; ++c) {
    for (Index k = count[static_cast<size_t>(c)]; k < count[static_cast<size_t>(c) + 1]; ++k) {
      const Index r = rows[static_cast<size_t>(k)];
      for (const Index* other = pattern.begin(r); other != pattern.end(r); ++other) {
        const int taken = colour[static_cast<size_t>(*other)];
        if (taken >= 0) used_by[static_cast<size_t>(taken)] = c;
      }
    }
    int chosen = 0;
    while (chosen < colours && used_by[static_cast<size_t>(chosen)] == c) ++chosen;
    if (chosen == colours) {
      ++colours;
      used_by.push_back(-1);
    }
    colour[static_cast<size_t>(c)] = chosen;
  }
  return colours;
}

RowPattern identity_pattern(Index count, Index first) {
  RowPattern p;
  std::vector<Index> one;
  for (Index i = 0; i < count; ++i) {
    one.push_back(first + i);
    p.append_row(one);
  }
  return p;
}

ColouredPattern colour_pattern(const RowPattern& pattern, Index columns) {
  ColouredPattern c;
  std::vector<int> colour;
  c.columns.assign(static_cast<size_t>(colour_columns(pattern, columns, colour)), {});
  for (Index k = 0; k < columns; ++k) c.columns[static_cast<size_t>(colour[static_cast<size_t>(k)])].push_back(k);
  std::vector<Eigen::Triplet<double, int>> entries;
  entries.reserve(static_cast<size_t>(pattern.nonzeros()));
  for (Index r = 0; r < pattern.rows(); ++r)
    for (const Index* k = pattern.begin(r); k != pattern.end(r); ++k) entries.emplace_back(static_cast<int>(r), static_cast<int>(*k), 0.0);
  c.shape.resize(pattern.rows(), columns);
  c.shape.setFromTriplets(entries.begin(), entries.end());
  c.shape.makeCompressed();
  c.entries.assign(c.columns.size(), {});
  for (Index k = 0; k < columns; ++k)
    for (Index v = c.shape.outerIndexPtr()[k]; v < c.shape.outerIndexPtr()[k + 1]; ++v)
      c.entries[static_cast<size_t>(colour[static_cast<size_t>(k)])].emplace_back(c.shape.innerIndexPtr()[v], v);
  return c;
}

bool gather_dependence(const Block& b, const Context& c, PortRef result, PortRef argument, const RowPattern& p,
                       std::vector<std::vector<Index>>& rows, double& total, double budget, std::vector<Index>& all) {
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
}

}  // namespace terminus
