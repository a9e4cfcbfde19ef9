// The Newton matrices' sparse LU, real and complex, against Eigen's SparseLU (a different
// implementation): KLU and UMFPACK, each refactored with new values on the same pattern; and
// the automatic choice, KLU for a chain and for a grid of 22,500 unknowns (where it is the
// faster; radau5's test on a larger grid sees UMFPACK chosen, tests/diagrams/implicit_test.cpp).
#include "linear/sparse_lu.hpp"
#include "tests/support/test_matrices.hpp"

#include <Eigen/SparseLU>
#include <gtest/gtest.h>

#include <complex>

namespace terminus {
namespace {

template <class Scalar>
void expect_solves_like_eigen(const SparseMatrix& pattern, const char* method,
                              typename SparseLu<Scalar>::Method named = SparseLu<Scalar>::Method::automatic) {
  using Sparse = Eigen::SparseMatrix<Scalar, Eigen::ColMajor, int>;
  using Column = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  SparseLu<Scalar> lu;
  lu.analyse(pattern, named);
  EXPECT_STREQ(lu.method(), method);
  for (double shift : {0.5, 3.0}) {
    Sparse a = pattern.cast<Scalar>();
    for (Index e = 0; e < a.nonZeros(); ++e) a.valuePtr()[e] *= Scalar(1.0 + 0.01 * static_cast<double>(e % 7));
    Scalar diagonal_shift = shift;
    if constexpr (!std::is_same_v<Scalar, double>) diagonal_shift = Scalar(0.1, shift);  // as E2's (alpha + i beta)/h
    for (Index i = 0; i < a.rows(); ++i) a.coeffRef(i, i) += diagonal_shift;  // every diagonal entry is in the pattern
    ASSERT_EQ(a.nonZeros(), pattern.nonZeros());
    ASSERT_TRUE(lu.factor(a.valuePtr()));
    Column x = Column::Ones(a.rows()) + Column::LinSpaced(a.rows(), 0, 1), b = x;
    lu.solve_in_place(x);
    Eigen::SparseLU<Sparse> reference(a);
    const Column expected = reference.solve(b);
    EXPECT_LT((x - expected).norm() / expected.norm(), 1e-11) << method << " shift " << shift;
  }
  EXPECT_GT(lu.factor_nonzeros(), static_cast<double>(pattern.nonZeros()) / 2);
}

SparseMatrix chain(int n) {
  SparseMatrix m(n, n);
  for (int i = 0; i < n; ++i) {
    m.insert(i, i) = 3;
    if (i > 0) m.insert(i, i - 1) = -1;
    if (i + 1 < n) m.insert(i, i + 1) = -1.2;
  }
  m.makeCompressed();
  return m;
}

TEST(SparseLu, KluAndUmfpackRealAndComplex) {
  using Real = SparseLu<double>;
  using Complex = SparseLu<std::complex<double>>;
  expect_solves_like_eigen<double>(chain(5000), "KLU");
  expect_solves_like_eigen<std::complex<double>>(chain(5000), "KLU");
  const SparseMatrix grid = test_matrices::grid(150, 0.5, 0.4);  // 22,500 unknowns, nearly symmetric pattern
  expect_solves_like_eigen<double>(grid, "KLU");
  expect_solves_like_eigen<double>(grid, "UMFPACK", Real::Method::umfpack);
  expect_solves_like_eigen<std::complex<double>>(grid, "UMFPACK", Complex::Method::umfpack);
  expect_solves_like_eigen<std::complex<double>>(chain(3000), "UMFPACK", Complex::Method::umfpack);
}

}  // namespace
}  // namespace terminus
