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

}  // namespace terminus
