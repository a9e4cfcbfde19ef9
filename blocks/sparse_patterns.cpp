#include "blocks/sparse_patterns.hpp"

#include <algorithm>
#include <stdexcept>

namespace terminus {

static int position(const SparseMatrix& m, Index row, Index col) {
  const int* begin = m.innerIndexPtr() + m.outerIndexPtr()[col];
  const int* end = m.innerIndexPtr() + m.outerIndexPtr()[col + 1];
  const int* it = std::lower_bound(begin, end, static_cast<int>(row));
  if (it == end || *it != row) throw std::logic_error("sparse pattern does not contain an expected entry");
  return static_cast<int>(it - m.innerIndexPtr());
}

std::vector<int> position_map(const SparseMatrix& from, const SparseMatrix& into, bool transposed) {
  std::vector<int> map;
  map.reserve(static_cast<size_t>(from.nonZeros()));
  for (Index j = 0; j < from.outerSize(); ++j)
    for (SparseMatrix::InnerIterator it(from, j); it; ++it)
      map.push_back(transposed ? position(into, it.col(), it.row()) : position(into, it.row(), it.col()));
  return map;
}

std::vector<int> dense_block_map(Index rows, Index cols, Index r0, Index c0, const SparseMatrix& into) {
  std::vector<int> map;
  map.reserve(static_cast<size_t>(rows * cols));
  for (Index j = 0; j < cols; ++j)
    for (Index i = 0; i < rows; ++i) map.push_back(position(into, r0 + i, c0 + j));
  return map;
}

SparseMatrix pattern_of(const SparseMatrix& m) {
  SparseMatrix p = m;
  std::fill(p.valuePtr(), p.valuePtr() + p.nonZeros(), 1.0);
  return p;
}

void set_sparse_pattern(const Context& c, OutputPort y, const SparseMatrix& p) {
  for (int k = 0; k < c.output_orders(y); ++k) {
    SparseMatrix& out = k == 0 ? c.out_sparse(y) : c.dout_sparse(y, k);
    out = p;
    out.makeCompressed();
    std::fill(out.valuePtr(), out.valuePtr() + out.nonZeros(), 0.0);
  }
}

}  // namespace terminus
