// The column colouring of a sparsity pattern, against what the patterns allow: no two columns
// of a colour share a row, and a band of width b or a 5-point stencil takes few colours.
#include "core/sparsity.hpp"

#include <gtest/gtest.h>

#include <set>

using namespace terminus;

namespace {

void expect_proper(const RowPattern& p, const std::vector<int>& colour) {
  for (Index r = 0; r < p.rows(); ++r) {
    std::set<int> seen;
    for (const Index* c = p.begin(r); c != p.end(r); ++c) EXPECT_TRUE(seen.insert(colour[static_cast<size_t>(*c)]).second) << "row " << r;
  }
}

TEST(Colouring, ATridiagonalPatternTakesThreeColours) {
  RowPattern p;
  const Index n = 50;
  std::vector<Index> row;
  for (Index i = 0; i < n; ++i) {
    for (Index j = std::max<Index>(0, i - 1); j <= std::min(n - 1, i + 1); ++j) row.push_back(j);
    p.append_row(row);
  }
  std::vector<int> colour;
  EXPECT_EQ(colour_columns(p, n, colour), 3);
  expect_proper(p, colour);
}

// The 5-point stencil on a 30 x 30 grid: a column's neighbours are the columns within grid
// distance 2, 12 of them, so greedy colouring needs at least 5 and at most 13 colours.
TEST(Colouring, AFivePointStencilTakesAFewColoursWhateverTheGrid) {
  const Index m = 30, n = m * m;
  RowPattern p;
  std::vector<Index> row;
  for (Index j = 0; j < m; ++j)
    for (Index i = 0; i < m; ++i) {
      row.push_back(i + m * j);
      if (i > 0) row.push_back(i - 1 + m * j);
      if (i + 1 < m) row.push_back(i + 1 + m * j);
      if (j > 0) row.push_back(i + m * (j - 1));
      if (j + 1 < m) row.push_back(i + m * (j + 1));
      p.append_row(row);
    }
  std::vector<int> colour;
  const int colours = colour_columns(p, n, colour);
  EXPECT_GE(colours, 5);
  EXPECT_LE(colours, 8);
  expect_proper(p, colour);
}

TEST(Colouring, ADenseRowMakesEveryColumnItsOwnColour) {
  RowPattern p;
  std::vector<Index> row{0, 1, 2, 3};
  p.append_row(row);
  std::vector<int> colour;
  EXPECT_EQ(colour_columns(p, 4, colour), 4);
}

}  // namespace
