// Matrix algebra blocks: values against hand-computed results, and the sparse and
// dense variants of each operation agreeing to rounding.
#include "tests/support/block_harness.hpp"
#include "tests/support/derivative_samples.hpp"
#include "tests/support/diagram_helpers.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

using namespace terminus;
using namespace terminus::testing;
using ::testing::HasSubstr;

namespace {

// Samples for the derivative-rule check (tests/support/derivative_samples.hpp).
TERMINUS_DERIVATIVE_SAMPLES(
    {"sin", "y = sin(U)"},
    {"cos", "y = cos(U)"},
    {"tan", "y = tan(0.5*U)"},
    {"exp", "y = exp(U)"},
    {"log", "y = log(U)"},
    {"sqrt", "y = sqrt(U)"},
    {"abs", "y = abs(V)"},
    {"sign", "y = sign(V) .* U"},
    {"tanh", "y = tanh(U)"},
    {"sinh", "y = sinh(U)"},
    {"cosh", "y = cosh(U)"},
    {"atan", "y = atan(V)"},
    {"sum", "y = U - 2*V + 1"},
    {"mtimes", "y = U*V + s*U"},
    {"gain", "y = gain(U, k = [1, 2; 3, 4])"},
    {"hadamard", "y = U .* V"},
    {"rdivide", "y = V ./ U"},
    {"power", "y = U .^ 2.5"},
    {"transpose", "y = V'"},
    {"concat", "y = [U, w; w', s]"},
    {"index", "y = V(2, :) + V(:, 1)'"},
    {"reshape", "y = reshape(V, rows = 1, cols = 4)"},
    {"vec", "y = vec(V)"},
    {"reshape_as", "y = reshape(V, size(vec(U)))"});

Matrix m2(double a, double b, double c, double d) { return (Matrix(2, 2) << a, b, c, d).finished(); }

// mtimes alone: Leibniz, d2(ab) = d2a b + 2 da db + a d2b.
TEST(MatrixProduct, AloneFollowsTheProductRule) {
  const Matrix a = m2(1, 2, 3, 4), da = m2(0, 1, -1, 0.5), d2a = m2(2, 0, 0, -1);
  const Matrix b = (Matrix(2, 3) << 1, 0, 2, -1, 3, 1).finished(), db = (Matrix(2, 3) << 0, 1, 0, 1, 0, -2).finished();
  BlockHarness h("mtimes");
  h.input("a", a, {da, d2a}).input("b", b, {db});  // d2b not given: zero
  EXPECT_EQ(h.output(), a * b);
  EXPECT_EQ(h.output("y", 1), da * b + a * db);
  EXPECT_EQ(h.output("y", 2), d2a * b + 2 * da * db);
}

// sum alone: y = sum_i sign_i weight_i u_i, a 1x1 term broadcast to every element.
TEST(Sum, AloneWithSignsAndWeights) {
  BlockHarness h("sum", {{"signs", std::string("+-+")}, {"weights", (Matrix(1, 3) << 1, 2, 0.5).finished()}});
  h.input(0, m2(1, 2, 3, 4), {m2(1, 0, 0, 1)}).input(1, m2(1, 1, 1, 1)).input(2, Matrix::Constant(1, 1, 4.0), {Matrix::Constant(1, 1, 2.0)});
  EXPECT_EQ(h.output(), m2(1, 2, 3, 4) - 2 * m2(1, 1, 1, 1) + Matrix::Constant(2, 2, 2.0));
  EXPECT_EQ(h.output("y", 1), m2(2, 1, 1, 2));
}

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
