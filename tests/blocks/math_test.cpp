// Matrix algebra blocks: values against hand-computed results, and the sparse and
// dense variants of each operation agreeing to rounding.
#include "tests/support/diagram_helpers.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

using namespace terminus;
using namespace terminus::testing;
using ::testing::HasSubstr;

namespace {

Matrix m2(double a, double b, double c, double d) { return (Matrix(2, 2) << a, b, c, d).finished(); }

TEST(Sum, SignsAndScalarBroadcast) {
  EXPECT_EQ(evaluate_logged("y = [1, 2; 3, 4] - [1, 1; 1, 1] + 10\nlog y\n", "y"), m2(10, 11, 12, 13));
  EXPECT_EQ(evaluate_logged("y = -[1, 2; 3, 4]\nlog y\n", "y"), m2(-1, -2, -3, -4));
}

TEST(MatrixProduct, ProductAndScalarGain) {
  EXPECT_EQ(evaluate_logged("y = [1, 2; 3, 4]*[0, 1; 1, 0]\nlog y\n", "y"), m2(2, 1, 4, 3));
  EXPECT_EQ(evaluate_logged("y = 2*[1, 2; 3, 4]\nlog y\n", "y"), m2(2, 4, 6, 8));
  EXPECT_EQ(evaluate_logged("y = [1, 2; 3, 4]*3\nlog y\n", "y"), m2(3, 6, 9, 12));
}

TEST(Gain, ScalarAndMatrix) {
  EXPECT_EQ(evaluate_logged("y = gain([1; 2], k = [1, 1; 0, 2])\nlog y\n", "y"), (Matrix(2, 1) << 3, 4).finished());
  EXPECT_EQ(evaluate_logged("y = gain([1; 2], k = -2)\nlog y\n", "y"), (Matrix(2, 1) << -2, -4).finished());
}

TEST(Elementwise, ProductDivisionPowerTranspose) {
  EXPECT_EQ(evaluate_logged("y = [1, 2; 3, 4] .* [2, 2; 3, 3]\nlog y\n", "y"), m2(2, 4, 9, 12));
  EXPECT_EQ(evaluate_logged("y = [2, 4; 9, 8] ./ [2, 2; 3, 4]\nlog y\n", "y"), m2(1, 2, 3, 2));
  EXPECT_EQ(evaluate_logged("y = [1, 2; 3, 4] .^ 2\nlog y\n", "y"), m2(1, 4, 9, 16));
  EXPECT_EQ(evaluate_logged("y = [1, 2; 3, 4]'\nlog y\n", "y"), m2(1, 3, 2, 4));
}

TEST(Reshape, ColumnMajorAsMatlab) {
  Matrix y = evaluate_logged("y = reshape([1, 2, 3; 4, 5, 6], rows = 3, cols = 2)\nlog y\n", "y");
  EXPECT_EQ(y, (Matrix(3, 2) << 1, 5, 4, 3, 2, 6).finished());
  EXPECT_EQ(evaluate_logged("y = vec([1, 2; 3, 4])\nlog y\n", "y"), (Matrix(4, 1) << 1, 3, 2, 4).finished());
  EXPECT_THAT(compile_error("y = reshape(ones(2, 3), rows = 4, cols = 2)\n"), HasSubstr("cannot reshape 6 elements into 4x2"));
}

// Sparse and dense variants of the same operation, at a time where nothing is special.
const std::string sparse_and_dense =
    "S = (2 + sin(t))*laplacian2d(3, 2) + t*speye(6)\n"
    "D = (2 + sin(t))*[4, -1, 0, -1, 0, 0; -1, 4, -1, 0, -1, 0; 0, -1, 4, 0, 0, -1;"
    " -1, 0, 0, 4, -1, 0; 0, -1, 0, -1, 4, -1; 0, 0, -1, 0, -1, 4] + t*eye(6)\n"
    "v = [1; 2; 3; 4; 5; 6]*cos(t)\n";

void expect_same(const std::string& sparse, const std::string& dense) {
  Matrix a = evaluate_logged(sparse_and_dense + "y = " + sparse + "\nlog y\n", "y", 0.8);
  Matrix b = evaluate_logged(sparse_and_dense + "y = " + dense + "\nlog y\n", "y", 0.8);
  ASSERT_EQ(a.rows(), b.rows());
  EXPECT_LT((a - b).norm(), 1e-14 * std::max(1.0, b.norm())) << sparse << " vs " << dense;
}

TEST(Sparse, SumProductTransposeConcatAgreeWithDense) {
  expect_same("S", "D");
  expect_same("S + 2*S' - speye(6)", "D + 2*D' - eye(6)");
  expect_same("S*v", "D*v");
  expect_same("v'*S", "v'*D");
  expect_same("[S, speye(6); v', zeros(1, 6)]", "[D, eye(6); v', zeros(1, 6)]");
  expect_same("S \\ v", "D \\ v");
  expect_same("norm(S)", "norm(D)");
  expect_same("trace(S)", "trace(D)");
  expect_same("S + D", "2*D");  // a sparse plus a dense matrix is dense
}

TEST(Sparse, StaysSparseWhereTheResultIsSparse) {
  auto c = compile_text(sparse_and_dense + "a = S + S'\nb = 3*S\nc = S'\nd = [S, S]\ne = S*v\nf = S + D\n");
  auto sparse = [&](const char* name) { return c->shape({c->diagram().find(name), 0, 0}).sparse; };
  EXPECT_TRUE(sparse("a"));
  EXPECT_TRUE(sparse("b"));
  EXPECT_TRUE(sparse("c"));
  EXPECT_TRUE(sparse("d"));
  EXPECT_FALSE(sparse("e"));
  EXPECT_FALSE(sparse("f"));
}

TEST(Concat, BlockMatrices) {
  Matrix y = evaluate_logged("y = [eye(2), [5; 6]; [7, 8], 9]\nlog y\n", "y");
  EXPECT_EQ(y, (Matrix(3, 3) << 1, 0, 5, 0, 1, 6, 7, 8, 9).finished());
}

TEST(Index, SelectionsAndBounds) {
  EXPECT_EQ(evaluate_logged("A = [1, 2, 3; 4, 5, 6]\ny = A([2, 1], [3, 1])\nlog y\n", "y"), m2(6, 4, 3, 1));
  EXPECT_THAT(compile_error("A = [1, 2, 3; 4, 5, 6]\ny = A(3, 1)\n"), HasSubstr("row index 3 is out of bounds for a 2x3 signal"));
}

}  // namespace
