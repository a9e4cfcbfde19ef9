// The interruptible LU against Eigen's PartialPivLU (a different implementation) and against
// exact solutions, and its pauses.
#include "linear/blocked_lu.hpp"

#include <Eigen/LU>
#include <gtest/gtest.h>

#include <complex>
#include <stdexcept>

namespace terminus {
namespace {

template <class Scalar>
void expect_solves_like_eigen(Index n) {
  using Lu = BlockedLu<Scalar>;
  std::srand(static_cast<unsigned>(n));
  const typename Lu::Square a = Lu::Square::Random(n, n);
  const typename Lu::Column b = Lu::Column::Random(n);
  Lu lu;
  lu.compute(a);
  const typename Lu::Column x = lu.solve(b);
  const typename Lu::Column reference = Eigen::PartialPivLU<typename Lu::Square>(a).solve(b);
  EXPECT_LT((x - reference).norm() / reference.norm(), 1e-10) << n;
  EXPECT_LT((a * x - b).norm() / (a.norm() * x.norm()), 1e-14) << n;
  // P A = L U, with P from the transpositions in order.
  typename Lu::Square pa = a;
  for (Index i = 0; i < n; ++i) pa.row(i).swap(pa.row(lu.transpositions()[static_cast<size_t>(i)]));
  const typename Lu::Square l = lu.packed().template triangularView<Eigen::UnitLower>();
  const typename Lu::Square u = lu.packed().template triangularView<Eigen::Upper>();
  EXPECT_LT((pa - l * u).norm() / a.norm(), 1e-14) << n;
  // Partial pivoting: no multiplier above 1 in magnitude.
  EXPECT_LE(l.cwiseAbs().maxCoeff(), 1.0 + 1e-15);
}

TEST(BlockedLu, SolvesRandomSystemsAsEigensLuDoes) {
  for (Index n : {1, 2, 63, 64, 65, 200, 333}) {
    expect_solves_like_eigen<double>(n);
    expect_solves_like_eigen<std::complex<double>>(n);
  }
}

// A = P U with U unit upper bidiagonal and P the reversal: every pivot is a swap, and
// A x = b has the exact solution x_i = 1 for b = P U 1 = P (2, ..., 2, 1).
TEST(BlockedLu, PivotsWhereTheDiagonalIsZero) {
  const Index n = 150;
  Matrix u = Matrix::Identity(n, n);
  for (Index i = 0; i + 1 < n; ++i) u(i, i + 1) = 1;
  const Matrix a = u.colwise().reverse();
  Vector b = Vector::Constant(n, 2.0);
  b[n - 1] = 1;
  b = b.reverse().eval();
  BlockedLu<double> lu;
  lu.compute(a);
  EXPECT_LT((lu.solve(b) - Vector::Ones(n)).lpNorm<Eigen::Infinity>(), 1e-15);
}

TEST(BlockedLu, ASingularMatrixSolvesToNonFiniteValues) {
  Matrix a = Matrix::Random(100, 100);
  a.row(70).setZero();  // stays exactly zero through the elimination, to a zero pivot
  BlockedLu<double> lu;
  lu.compute(a);
  EXPECT_FALSE(lu.solve(Vector::Ones(100)).allFinite());
}

// Higham's estimate against the exact 1 / (||A||_1 ||A^-1||_1): a lower bound of ||A^-1||_1,
// so never below the true rcond, and within a factor of 3 of it on these matrices.
TEST(BlockedLu, ConditionEstimateIsWithinAFactorOfTheExactOne) {
  for (Index n : {1, 2, 7, 150, 300}) {
    std::srand(static_cast<unsigned>(100 + n));
    Matrix a = Matrix::Random(n, n);
    a.col(0) *= 1e-6;  // a condition near 1e6 and more
    BlockedLu<double> lu;
    lu.compute(a);
    const double norm1 = a.cwiseAbs().colwise().sum().maxCoeff();
    const double exact = 1 / (norm1 * a.inverse().cwiseAbs().colwise().sum().maxCoeff());
    const double estimate = lu.reciprocal_condition(norm1);
    EXPECT_GE(estimate, exact * (1 - 1e-6)) << n;
    EXPECT_LE(estimate, 3 * exact) << n;
  }
}

// 2/3 n^3 operations, a pause at least every work_between_pauses of them; a pause that
// throws ends the factorisation there.
TEST(BlockedLu, PausesThroughoutAndStopsWhenAPauseThrows) {
  const Index n = 800;
  const Matrix a = Matrix::Random(n, n);
  long pauses = 0;
  BlockedLu<double> lu;
  lu.compute(a, [&] { ++pauses; });
  const double work = 2.0 / 3.0 * static_cast<double>(n) * n * n;
  EXPECT_GE(pauses, static_cast<long>(work / BlockedLu<double>::work_between_pauses));
  EXPECT_GE(pauses, n / BlockedLu<double>::panel_width);
  long before_stop = 0;
  EXPECT_THROW(lu.compute(a,
                          [&] {
                            if (++before_stop == 3) throw std::runtime_error("stop");
                          }),
               std::runtime_error);
  EXPECT_EQ(before_stop, 3);
}

}  // namespace
}  // namespace terminus
