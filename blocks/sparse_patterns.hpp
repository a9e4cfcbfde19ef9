// Helpers for blocks with sparse outputs: the pattern is fixed in prepare(), and each
// evaluation only scatters values through precomputed position maps.
#pragma once

#include "core/block.hpp"
#include "core/value.hpp"

#include <vector>

namespace terminus {

// Position in `into` (an index into its value array) of every stored entry of `from`,
// in from's storage order; `into` must contain from's pattern (transposed if asked).
std::vector<int> position_map(const SparseMatrix& from, const SparseMatrix& into, bool transposed = false);

// Position in `into` of every entry (i, j) of a dense rows x cols block placed at (r0, c0),
// column-major.
std::vector<int> dense_block_map(Index rows, Index cols, Index r0, Index c0, const SparseMatrix& into);

// The same pattern with every stored value 1, so that sums of patterns never cancel.
SparseMatrix pattern_of(const SparseMatrix& m);

// Gives every wired order of a sparse output the pattern `p` (values zero).
void set_sparse_pattern(const Context& c, OutputPort y, const SparseMatrix& p);

}  // namespace terminus
