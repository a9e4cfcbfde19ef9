// Sparsity patterns of Jacobians, and the colouring of their columns that lets one tangent
// sweep along a sum of columns give all of them (Curtis, Powell & Reid 1974): columns that
// share no row have the same colour, and a row's entry in each is its value in the sweep.
#pragma once

#include "core/block.hpp"
#include "core/value.hpp"

#include <vector>

namespace terminus {

// Compressed rows: row i may be nonzero in columns[start[i]] .. columns[start[i+1] - 1],
// sorted, each once.
struct RowPattern {
  std::vector<Index> start{0};
  std::vector<Index> columns;

  Index rows() const { return static_cast<Index>(start.size()) - 1; }
  Index nonzeros() const { return static_cast<Index>(columns.size()); }
  const Index* begin(Index row) const { return columns.data() + start[static_cast<size_t>(row)]; }
  const Index* end(Index row) const { return columns.data() + start[static_cast<size_t>(row) + 1]; }
  // Appends a row from `cols` (any order, repeats allowed), which it empties.
  void append_row(std::vector<Index>& cols);
};

// Where entry (row, column) of a compressed column-major matrix is stored in its values;
// the entry must be in the pattern.
Index value_index(const SparseMatrix& m, Index row, Index column);

// One colour per column (0, 1, ...) such that no two columns of a colour share a row: greedy,
// columns taken in order (a 5-point stencil on a grid gets 5 to 7 colours, a band of width
// b gets b). `columns` is the pattern's column count. Returns the number of colours.
int colour_columns(const RowPattern& pattern, Index columns, std::vector<int>& colour);

// Row i depends on column first + i alone, for count rows.
RowPattern identity_pattern(Index count, Index first = 0);

// A pattern as a compressed matrix (its values 0) with its columns coloured (colour_columns):
// each colour's columns, and the (row, value index) of each entry that colour's sweep gives.
struct ColouredPattern {
  SparseMatrix shape;
  std::vector<std::vector<Index>> columns;
  std::vector<std::vector<std::pair<Index, Index>>> entries;
  int colours() const { return static_cast<int>(columns.size()); }
};
ColouredPattern colour_pattern(const RowPattern& pattern, Index columns);

// rows[i] (one per element of a block's result) += the columns that element may depend on,
// through the block's declared dependence (Block::dependence) on one argument whose elements
// depend on the columns in p. A Dependence::all adds r x (p's distinct columns) to `total`;
// false (gathering should stop) past `budget`, or where the block's pattern does not fit.
// `scratch` is work space.
bool gather_dependence(const Block& b, const Context& c, PortRef result, PortRef argument, const RowPattern& p,
                       std::vector<std::vector<Index>>& rows, double& total, double budget, std::vector<Index>& scratch);

}  // namespace terminus
