// Linear algebra blocks: solve (dense LU, KLU, CHOLMOD) against Eigen's reference
// solvers, singular matrices, reuse of the symbolic analysis; right solve, inverse,
// trace, Kronecker product and norms against hand-computed values.
#include "tests/support/block_harness.hpp"
#include "tests/support/derivative_samples.hpp"
#include "tests/support/diagram_helpers.hpp"
#include "linear/dense_lu.hpp"

#include <Eigen/LU>
#include <Eigen/QR>

#include <Eigen/SparseCholesky>
#include <Eigen/SparseLU>
#include <unsupported/Eigen/KroneckerProduct>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>

using namespace terminus;
using namespace terminus::testing;
using ::testing::HasSubstr;

namespace {

// Samples for the derivative-rule check (tests/support/derivative_samples.hpp).
TERMINUS_DERIVATIVE_SAMPLES(
    {"solve", "y = M \\ B"},
    {"mrdivide", "y = B' / M"},
    {"inv", "y = inv(M)"},
    {"trace", "y = trace(U*V)"},
    {"kron", "y = kron(U, w)"},
    {"norm", "y = [norm(V), norm(U, inf), norm(V, 2), norm(w, 2)]"});

// The 2-D Laplacian built independently of the block: kron(I, L) + kron(L, I).
SparseMatrix reference_laplacian2d(int nx, int ny) {
  auto tridiag = [](int n) {
    SparseMatrix l(n, n);
    std::vector<Eigen::Triplet<double>> e;
    for (int i = 0; i < n; ++i) {
      e.emplace_back(i, i, 2.0);
      if (i > 0) e.emplace_back(i, i - 1, -1.0);
      if (i + 1 < n) e.emplace_back(i, i + 1, -1.0);
    }
    l.setFromTriplets(e.begin(), e.end());
    return l;
  };
  SparseMatrix ix(nx, nx), iy(ny, ny);
  ix.setIdentity();
  iy.setIdentity();
  SparseMatrix a = Eigen::kroneckerProduct(iy, tridiag(nx));
  SparseMatrix b = Eigen::kroneckerProduct(tridiag(ny), ix);
  return a + b;
}

// solve alone: differentiating M X = B gives M dX = dB - dM X and M d2X = d2B - 2 dM dX - d2M X.
TEST(Solve, AloneValueAndTwoDerivativesMatchFullPivotLu) {
  const Matrix m = (Matrix(3, 3) << 0.1, 2, 0.3, 1.5, 0.2, 0.1, 0.4, 0.6, 3).finished();  // needs pivoting
  const Matrix dm = (Matrix(3, 3) << 0.3, -0.1, 0, 0.2, 0.5, 0.1, 0, 0.2, -0.4).finished();
  const Matrix d2m = (Matrix(3, 3) << -0.2, 0, 0.1, 0.3, 0, 0, 0.1, -0.5, 0.2).finished();
  const Matrix b = (Matrix(3, 2) << 1, 2, 3, 4, 5, 6).finished();
  const Matrix db = (Matrix(3, 2) << 0.5, 0, -1, 0.2, 0.1, 0.3).finished();
  const Matrix d2b = (Matrix(3, 2) << 0, 0.4, 0.2, -0.3, 1, 0).finished();
  BlockHarness h("solve");
  h.input("M", m, {dm, d2m}).input("B", b, {db, d2b});
  const Eigen::FullPivLU<Matrix> lu(m);
  const Matrix x = lu.solve(b), dx = lu.solve(db - dm * x), d2x = lu.solve(d2b - 2 * dm * dx - d2m * x);
  EXPECT_LT((h.output("X") - x).norm(), 1e-13 * x.norm());
  EXPECT_LT((h.output("X", 1) - dx).norm(), 1e-13 * dx.norm());
  EXPECT_LT((h.output("X", 2) - d2x).norm(), 1e-13 * d2x.norm());
}

// A constant M (its derivatives known to be zero) leaves M dX = dB.
TEST(Solve, AloneWithAConstantMatrix) {
  const Matrix m = (Matrix(2, 2) << 2, 1, 1, 3).finished(), b = (Matrix(2, 1) << 1, 2).finished(), db = (Matrix(2, 1) << 0.5, -1).finished();
  BlockHarness h("solve");
  h.input("M", m).input("B", b, {db});
  EXPECT_LT((h.output("X", 1) - m.fullPivLu().solve(db)).norm(), 1e-15);
}

TEST(Solve, DenseMatchesEigenFullPivotLu) {
  const std::string text = "M = [4 + sin(t), 1, 2; 1, 3, cos(t); 0.5, t, 5]\nB = [1, 2; 3, 4; 5, 6]\nX = M \\ B\nlog X\n";
  Matrix x = evaluate_logged(text, "X", 0.4);
  Matrix m(3, 3), b(3, 2);
  m << 4 + std::sin(0.4), 1, 2, 1, 3, std::cos(0.4), 0.5, 0.4, 5;
  b << 1, 2, 3, 4, 5, 6;
  EXPECT_LT((x - m.fullPivLu().solve(b)).norm(), 1e-13);
}

// A nonsymmetric sparse system: Laplacian plus a time-varying convection term.
const std::string convection =
    "L = laplacian2d(12, 9)\nD = tridiag(108, -1, 1, 0)\nM = L + (2 + sin(t))*speye(108) + (1 + cos(t))*D\n"
    "b = [ones(54, 1); 2*ones(54, 1)]\n";

SparseMatrix reference_convection(double t) {
  SparseMatrix id(108, 108);
  id.setIdentity();
  SparseMatrix d(108, 108);
  std::vector<Eigen::Triplet<double>> e;
  for (int i = 0; i < 108; ++i) {
    e.emplace_back(i, i, 1.0);
    if (i > 0) e.emplace_back(i, i - 1, -1.0);
  }
  d.setFromTriplets(e.begin(), e.end());
  return reference_laplacian2d(12, 9) + (2 + std::sin(t)) * id + (1 + std::cos(t)) * d;
}

Vector reference_rhs() {
  Vector b(108);
  b << Vector::Ones(54), 2 * Vector::Ones(54);
  return b;
}

TEST(Solve, SparseNonsymmetricUsesKluAndMatchesEigenSparseLu) {
  auto c = compile_text(convection + "x = M \\ b\nlog x\n");
  Vector x0, xdot;
  c->initial_state(x0);
  Eigen::SparseLU<SparseMatrix> reference;
  for (double t : {0.0, 0.3, 1.1}) {
    c->evaluate(t, x0.data(), xdot.data());
    reference.compute(reference_convection(t));
    Vector expected = reference.solve(reference_rhs());
    EXPECT_LT((c->signal(c->diagram().logs()[0].signal).value() - expected).norm(), 1e-12 * expected.norm()) << "t = " << t;
  }
  auto stats = block_statistics(*c, "x");
  EXPECT_GE(stats["factor_nonzeros"], 108 + 4 * 108 - 2 * (12 + 9));  // at least the matrix's own entries
  EXPECT_EQ(stats["symbolic_analyses"], 1);  // once per run, in prepare
  EXPECT_EQ(stats["factorisations"] + stats["refactorisations"], 3);
  EXPECT_GE(stats["refactorisations"], 2);   // the pivot order was reused
}

TEST(Solve, SparseSpdUsesCholmodAndMatchesEigenLlt) {
  auto c = compile_text("M = laplacian2d(12, 9) + (2 + sin(t))*speye(108)\nb = [ones(54, 1); 2*ones(54, 1)]\n"
                        "x = solve(M, b, method = \"cholmod\")\nlog x\n");
  Vector x0, xdot;
  c->initial_state(x0);
  SparseMatrix id(108, 108);
  id.setIdentity();
  Eigen::SimplicialLLT<SparseMatrix> reference;
  for (double t : {0.0, 0.5, 2.0}) {
    c->evaluate(t, x0.data(), xdot.data());
    reference.compute(reference_laplacian2d(12, 9) + (2 + std::sin(t)) * id);
    Vector expected = reference.solve(reference_rhs());
    EXPECT_LT((c->signal(c->diagram().logs()[0].signal).value() - expected).norm(), 1e-12 * expected.norm()) << "t = " << t;
  }
  auto stats = block_statistics(*c, "x");
  EXPECT_GE(stats["factor_nonzeros"], 108 + 2 * 108 - 12 - 9);  // at least the lower triangle of M
  EXPECT_EQ(stats["symbolic_analyses"], 1);
  EXPECT_EQ(stats["factorisations"], 3);
}

TEST(Solve, TheThreeMethodsAgreeOnAnSpdMatrix) {
  const std::string base = "M = laplacian2d(7, 5) + (2 + sin(t))*speye(35)\nB = [ones(35, 1), (1:35)']\n";
  Matrix klu = evaluate_logged(base + "X = solve(M, B, method = \"klu\")\nlog X\n", "X", 0.9);
  Matrix cholmod = evaluate_logged(base + "X = solve(M, B, method = \"cholmod\")\nlog X\n", "X", 0.9);
  Matrix lu = evaluate_logged(base + "X = solve(M, B, method = \"lu\")\nlog X\n", "X", 0.9);
  EXPECT_LT((klu - lu).norm(), 1e-12 * lu.norm());
  EXPECT_LT((cholmod - lu).norm(), 1e-12 * lu.norm());
}

// UMFPACK on a nonsymmetric sparse M (a convection term makes the 2-D Laplacian nonsymmetric),
// against Eigen's SparseLU at three times: one analysis, a factorisation per evaluation.
// method = "auto" on a sparse M: the choice is said (here KLU: 108 unknowns fill in little), and
// `simulate factorisation = ...` forces another on every automatic solve, not on one that names
// its own method; every choice solves alike (against dense LU).
TEST(Solve, TheAutomaticFactorisationIsSaidAndTheSettingForcesAnother) {
  const std::string base = "M = laplacian2d(12, 9) + (2 + sin(t))*speye(108) + 0.3*tridiag(108, 0, 0, 1)\nb = (1:108)'\n"
                           "x = solve(M, b)\ny = solve(M, b, method = \"lu\")\nlog x\nlog y\n";
  for (const std::string setting : {"", "umfpack", "klu"}) {
    auto c = compile_text(base + (setting.empty() ? "" : "simulate factorisation = " + setting + "\n"));
    Vector x0, xdot;
    c->initial_state(x0);
    c->evaluate(0.7, x0.data(), xdot.data());
    const auto& logs = c->diagram().logs();
    const Matrix x = c->signal(logs[0].signal).value(), y = c->signal(logs[1].signal).value();
    EXPECT_LT((x - y).norm(), 1e-12 * y.norm()) << setting;
    const std::vector<std::string> remarks = block_remarks(*c, "x");
    ASSERT_EQ(remarks.size(), 1u) << setting;
    if (setting.empty()) EXPECT_EQ(remarks[0].rfind("factorisation klu (automatic): n = 108", 0), 0u) << remarks[0];
    else EXPECT_EQ(remarks[0], "factorisation " + setting + " (the factorisation setting)");
    EXPECT_TRUE(block_remarks(*c, "y").empty());  // its own method: nothing chosen
  }
}

TEST(Solve, SparseNonsymmetricUsesUmfpackAndMatchesEigenSparseLu) {
  auto c = compile_text("M = laplacian2d(12, 9) + (2 + sin(t))*speye(108) + 0.3*tridiag(108, 0, 0, 1)\nb = [ones(54, 1); 2*ones(54, 1)]\n"
                        "x = solve(M, b, method = \"umfpack\")\nlog x\n");
  Vector x0, xdot;
  c->initial_state(x0);
  SparseMatrix id(108, 108), upper(108, 108);
  id.setIdentity();
  for (Index i = 0; i + 1 < 108; ++i) upper.insert(i, i + 1) = 1;
  Eigen::SparseLU<SparseMatrix> reference;
  for (double t : {0.0, 0.5, 2.0}) {
    c->evaluate(t, x0.data(), xdot.data());
    const SparseMatrix m = reference_laplacian2d(12, 9) + (2 + std::sin(t)) * id + 0.3 * upper;
    reference.compute(m);
    Vector expected = reference.solve(reference_rhs());
    EXPECT_LT((c->signal(c->diagram().logs()[0].signal).value() - expected).norm(), 1e-12 * expected.norm()) << "t = " << t;
  }
  auto stats = block_statistics(*c, "x");
  EXPECT_GE(stats["factor_nonzeros"], 108 + 4 * 108 - 2 * (12 + 9));
  EXPECT_EQ(stats["symbolic_analyses"], 1);
  EXPECT_EQ(stats["factorisations"], 3);
  const std::string base = "M = laplacian2d(7, 5) + (2 + sin(t))*speye(35)\nB = [ones(35, 1), (1:35)']\n";
  Matrix umfpack = evaluate_logged(base + "X = solve(M, B, method = \"umfpack\")\nlog X\n", "X", 0.9);
  Matrix lu = evaluate_logged(base + "X = solve(M, B, method = \"lu\")\nlog X\n", "X", 0.9);
  EXPECT_LT((umfpack - lu).norm(), 1e-12 * lu.norm());  // with two right-hand sides
  // an unsymmetric pattern (a superdiagonal without its partner): the unsymmetric strategy
  const std::string skew = "M = (3 + sin(t))*speye(40) + tridiag(40, 0, 0, 1)\nB = (1:40)'\n";
  Matrix u = evaluate_logged(skew + "X = solve(M, B, method = \"umfpack\")\nlog X\n", "X", 0.4);
  Matrix d = evaluate_logged(skew + "X = solve(M, B, method = \"lu\")\nlog X\n", "X", 0.4);
  EXPECT_LT((u - d).norm(), 1e-12 * d.norm());
}

TEST(Solve, SingularMatrixIsAClearErrorForEveryMethod) {
  for (const char* method : {"lu", "klu", "umfpack", "cholmod"}) {
    // At t = 1 the last diagonal entry vanishes (and the matrix is no longer SPD).
    auto r = run_text("d = [1; 1; 1 - t]\nM = [speye(2), zeros(2, 1); zeros(1, 2), 1 - t] + 0*speye(3)\n"
                      "x = integrator(solve(M, d, method = \"" + std::string(method) + "\"), initial = zeros(3, 1))\nlog x\n"
                      "simulate stop = 2, solver = ode4, step = 0.25\n");
    EXPECT_EQ(r.summary.status, RunStatus::failed) << method;
    EXPECT_THAT(r.summary.message, HasSubstr("at t = 1")) << method;
    EXPECT_THAT(r.summary.message, ::testing::AnyOf(HasSubstr("matrix is singular"), HasSubstr("not positive definite"))) << method;
  }
}

TEST(Solve, DenseSingularReportsRcondZero) {
  auto r = run_text("M = [1, 2; 2, 4*t]\nx = integrator(M \\ [1; 1], initial = zeros(2, 1))\nlog x\nsimulate stop = 2, solver = ode1, step = 0.5\n");
  EXPECT_EQ(r.summary.status, RunStatus::failed);
  EXPECT_THAT(r.summary.message, HasSubstr("at t = 1: solve 'M \\ [1; 1]' (test.tdl:2): matrix is singular (rcond 0)"));
}

TEST(Solve, NonSquareMatrixIsACompileError) {
  EXPECT_THAT(compile_error("x = ones(2, 3) \\ ones(2, 1)\n"), HasSubstr("the matrix of solve(M, B) must be square: ones(2, 3) is 2x3"));
  EXPECT_THAT(compile_error("x = solve(eye(2), [1; 1], method = \"klu\")\n"), HasSubstr("method \"klu\" needs a sparse M"));
}

// "[a, b; c, d]" for a matrix literal in a diagram, to 17 significant digits.
std::string literal(const Matrix& m) {
  std::string s = "[";
  char buf[40];
  for (Index i = 0; i < m.rows(); ++i)
    for (Index j = 0; j < m.cols(); ++j) {
      std::snprintf(buf, sizeof buf, "%.17g", m(i, j));
      s += buf;
      s += j + 1 < m.cols() ? ", " : i + 1 < m.rows() ? "; " : "]";
    }
  return s;
}

// Orders 1 to 6 take Eigen's fixed-size LU, larger ones the dynamic-size one: every order from
// 1 to 8 against Eigen's full-pivoting LU, for M(t) = M0 + sin(t) M1 whose small diagonal makes
// partial pivoting swap rows. Checks solve, its derivative dX = -M^-1 dM X, B / M and inv.
TEST(Solve, EveryOrderMatchesFullPivotLuWithDerivatives) {
  const double t = 0.7;
  for (int n = 1; n <= 8; ++n) {
    Matrix m0 = Matrix::Zero(n, n), m1(n, n), b(n, 2);
    for (int i = 0; i < n; ++i) {
      m0(i, (i + 1) % n) = 2.0 + i;  // a cyclic shift: pivoting is needed
      m0(i, i) += 0.01 * (i + 1);
      for (int j = 0; j < n; ++j) m1(i, j) = 0.1 * std::cos(1.0 + i + 2.0 * j);
      b(i, 0) = 1.0 + i;
      b(i, 1) = std::sin(3.0 * i);
    }
    const std::string text = "M = " + literal(m0) + " + sin(t)*" + literal(m1) + "\nB = " + literal(b) +
                             "\nX = M \\ B\ndX = der(X)\nY = B' / M\nV = inv(M)\nlog X, dX, Y, V\n";
    const Matrix m = m0 + std::sin(t) * m1, dm = std::cos(t) * m1;
    const Eigen::FullPivLU<Matrix> reference(m);
    const Matrix x = reference.solve(b);
    const Matrix dx = -reference.solve(dm * x);
    const Matrix y = m.transpose().fullPivLu().solve(b).transpose();
    const Matrix v = reference.inverse();
    EXPECT_LT((evaluate_logged(text, "X", t) - x).norm(), 1e-13 * x.norm()) << "n = " << n;
    EXPECT_LT((evaluate_logged(text, "dX", t) - dx).norm(), 1e-13 * dx.norm()) << "n = " << n;
    EXPECT_LT((evaluate_logged(text, "Y", t) - y).norm(), 1e-13 * y.norm()) << "n = " << n;
    EXPECT_LT((evaluate_logged(text, "V", t) - v).norm(), 1e-13 * v.norm()) << "n = " << n;
  }
}

TEST(Solve, SingularMatrixOfEveryOrderIsAnError) {
  for (int n = 1; n <= 8; ++n) {
    Matrix m = Matrix::Identity(n, n);
    m(n - 1, n - 1) = 0;  // times (1 - t): singular at t = 1
    const std::string text = "M = eye(" + std::to_string(n) + ") - " + literal(Matrix::Identity(n, n) - m) +
                             "*t\nx = integrator(M \\ ones(" + std::to_string(n) + ", 1), initial = zeros(" + std::to_string(n) +
                             ", 1))\nlog x\nsimulate stop = 2, solver = ode1, step = 0.5\n";
    auto r = run_text(text);
    EXPECT_EQ(r.summary.status, RunStatus::failed) << "n = " << n;
    EXPECT_THAT(r.summary.message, HasSubstr("at t = 1: solve")) << "n = " << n;
    EXPECT_THAT(r.summary.message, HasSubstr("matrix is singular (rcond 0)")) << "n = " << n;
  }
}

TEST(RightSolve, SolvesXMEqualsB) {
  Matrix x = evaluate_logged("M = [2, 1; 1, 3]\nB = [1, 2; 3, 4; 5, 6]\nX = B / M\nlog X\n", "X");
  Matrix m(2, 2), b(3, 2);
  m << 2, 1, 1, 3;
  b << 1, 2, 3, 4, 5, 6;
  EXPECT_LT((x * m - b).norm(), 1e-14);
}

TEST(Inverse, TimesTheMatrixIsTheIdentity) {
  Matrix x = evaluate_logged("M = [2, 1; 1, 3]\nX = inv(M)\nlog X\n", "X");
  Matrix expected(2, 2);
  expected << 3.0 / 5, -1.0 / 5, -1.0 / 5, 2.0 / 5;
  EXPECT_LT((x - expected).norm(), 1e-15);
}

// From order 256 on the dense solves factor with the interruptible LU (linear/blocked_lu).
// Against Eigen's full-pivoting LU, a different algorithm: solve with two derivatives,
// right solve and inverse of a well-conditioned random matrix of order 300.
TEST(Solve, LargeDenseOrdersMatchFullPivotLu) {
  const Index n = 300;
  std::srand(3);
  const Matrix m = Matrix::Random(n, n) + 20 * Matrix::Identity(n, n), dm = Matrix::Random(n, n), b = Matrix::Random(n, 2);
  const Matrix db = Matrix::Random(n, 2);
  BlockHarness solve("solve");
  solve.input("M", m, {dm}).input("B", b, {db});
  const Eigen::FullPivLU<Matrix> reference(m);
  const Matrix x = reference.solve(b);
  EXPECT_LT((solve.output("X") - x).norm() / x.norm(), 1e-13);
  // M dX + dM X = dB
  EXPECT_LT((solve.output("X", 1) - reference.solve(db - dm * x)).norm() / x.norm(), 1e-13);

  BlockHarness right("mrdivide");
  const Matrix bt = b.transpose();
  right.input(0, bt).input(1, m);
  const Matrix xt = Eigen::FullPivLU<Matrix>(m.transpose()).solve(b).transpose();  // X M = B'
  EXPECT_LT((right.output() - xt).norm() / xt.norm(), 1e-13);

  BlockHarness inverse("inv");
  inverse.input(0, m);
  EXPECT_LT((inverse.output() - reference.inverse()).norm() / reference.inverse().norm(), 1e-13);
}

// A factorisation long enough to need it stops for an interrupt inside the block's
// evaluation, which would otherwise run to its end.
TEST(Solve, ALargeDenseFactorisationStopsForAnInterrupt) {
  const Index n = 600;
  const std::atomic<bool> stop{true};
  BlockHarness solve("solve");
  solve.input("M", Matrix::Random(n, n) + 20 * Matrix::Identity(n, n)).input("B", Matrix::Ones(n, 1)).interrupt(&stop);
  EXPECT_THROW(solve.output("X"), RunInterrupted);
  BlockHarness inverse("inv");
  inverse.input(0, Matrix::Random(n, n) + 20 * Matrix::Identity(n, n)).interrupt(&stop);
  EXPECT_THROW(inverse.output(), RunInterrupted);
}

// Singular and nearly singular at order 300: a zero row gives rcond 0; a matrix with
// singular values 1 and 1e-10 has its estimated rcond
// within a factor of 10 of the true one (Higham's estimate is a lower bound of ||M^-1||_1);
// at 1e-18 it is refused.
TEST(Solve, LargeDenseSingularAndNearlySingularMatrices) {
  const Index n = 300;
  Matrix m = Matrix::Random(n, n) + 20 * Matrix::Identity(n, n);
  m.row(123).setZero();
  BlockHarness singular("solve");
  singular.input("M", m).input("B", Matrix::Ones(n, 1));
  try {
    singular.output("X");
    FAIL();
  } catch (const BlockFault& e) {
    EXPECT_STREQ(e.what(), "matrix is singular (rcond 0)");
  }
  std::srand(11);
  const Eigen::HouseholderQR<Matrix> q1(Matrix::Random(n, n)), q2(Matrix::Random(n, n));
  Vector sigma = Vector::Ones(n);
  sigma[200] = 1e-10;
  const Matrix u = q1.householderQ(), v = q2.householderQ();
  const Matrix near = u * sigma.asDiagonal() * v.transpose();
  const double exact = 1 / (near.cwiseAbs().colwise().sum().maxCoeff() * near.inverse().cwiseAbs().colwise().sum().maxCoeff());
  auto lu = make_dense_lu(n, 0.0);
  lu->factor(near);
  EXPECT_LE(lu->rcond(), 10 * exact);
  EXPECT_GE(lu->rcond(), exact * (1 - 1e-3));  // to the rounding of the explicit inverse
  EXPECT_EQ(lu->determinant_sign(), Eigen::FullPivLU<Matrix>(near).determinant() > 0 ? 1 : -1);
  sigma[200] = 1e-18;  // rcond near 1e-18, below the default rcond_min of 1e-14
  BlockHarness refused("solve");
  refused.input("M", Matrix(u * sigma.asDiagonal() * v.transpose())).input("B", Matrix::Ones(n, 1));
  EXPECT_THROW(refused.output("X"), BlockFault);
}

TEST(Trace, DenseAndSparse) {
  EXPECT_DOUBLE_EQ(evaluate_logged("y = trace([1, 2; 3, 4])\nlog y\n", "y")(0), 5);
  EXPECT_DOUBLE_EQ(evaluate_logged("y = trace(laplacian2d(3, 4))\nlog y\n", "y")(0), 48);
}

TEST(Kronecker, BlocksOfProducts) {
  Matrix y = evaluate_logged("y = kron([1, 2], [1; 10])\nlog y\n", "y");
  EXPECT_EQ(y, (Matrix(2, 2) << 1, 2, 10, 20).finished());
}

TEST(Norm, FrobeniusInfinityAndTwo) {
  const std::string A = "A = [3, 0; 4, -5]\n";
  EXPECT_DOUBLE_EQ(evaluate_logged(A + "y = norm(A)\nlog y\n", "y")(0), std::sqrt(50.0));
  EXPECT_DOUBLE_EQ(evaluate_logged(A + "y = norm(A, inf)\nlog y\n", "y")(0), 9.0);
  // 2-norm of A: the square root of the largest eigenvalue of A'A = [25, -20; -20, 25], i.e. sqrt(45)
  EXPECT_NEAR(evaluate_logged(A + "y = norm(A, 2)\nlog y\n", "y")(0), std::sqrt(45.0), 1e-14);
  EXPECT_DOUBLE_EQ(evaluate_logged("y = norm(2*laplacian1d(2))\nlog y\n", "y")(0), std::sqrt(40.0));
}

// MATLAB: the norm of an empty matrix is 0 for every kind (a fuzzer found norm(eye(0), 2) crashing)
TEST(Norm, OfAnEmptyMatrixIsZero) {
  for (const char* kind : {"", ", 2", ", inf"})
    for (const char* empty : {"eye(0)", "zeros(0, 3)", "zeros(3, 0)"})
      EXPECT_EQ(evaluate_logged(std::string("y = norm(sin(t) * ") + empty + kind + ")\nlog y\n", "y", 0.5)(0), 0.0)
          << empty << kind;
}

}  // namespace
