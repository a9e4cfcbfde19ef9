// The automatic factorisation (solve's method = "auto") on the matrices the issue names: the
// choice against the factorisation measured fastest on them (BENCHMARKS.md, "The automatic
// factorisation"), and the solution against Eigen's SparseLU, a different implementation.
#include "linear/factorisation_choice.hpp"
#include "linear/linear_solvers.hpp"
#include "tests/support/test_matrices.hpp"

#include <Eigen/SparseLU>
#include <gtest/gtest.h>

#include <cmath>

namespace terminus {
namespace {

using test_matrices::circuit;
using test_matrices::grid;

std::string chosen(const SparseMatrix& m) { return choose_factorisation(estimate_factorisation(m)).method; }

TEST(FactorisationChoice, UmfpackForTheNonsymmetricGridOfAMillionUnknowns) {
  const FactorisationEstimate e = estimate_factorisation(grid(1000, 2.3, 1.3));
  EXPECT_FALSE(e.symmetric);
  EXPECT_EQ(choose_factorisation(e).method, "umfpack") << choose_factorisation(e).reason;
}

TEST(FactorisationChoice, KluForACircuit) {
  const SparseMatrix m = circuit(100000);
  const FactorisationEstimate e = estimate_factorisation(m);
  EXPECT_FALSE(e.symmetric);
  EXPECT_LT(e.factor_nonzeros, 3.0 * static_cast<double>(m.nonZeros()));  // a circuit fills in little
  EXPECT_EQ(choose_factorisation(e).method, "klu") << choose_factorisation(e).reason;
}

// The 10^4-unknown SPD case, where KLU measured 14.4 ms a factorisation and CHOLMOD 29.8;
// at 10^5 CHOLMOD is the faster (312 against 628 ms), and at 4 10^4 they are even.
TEST(FactorisationChoice, TheFasterOfKluAndCholmodForTheSpdGrid) {
  const FactorisationEstimate e = estimate_factorisation(grid(100, 2 + std::sin(0.3)));
  EXPECT_TRUE(e.symmetric);
  EXPECT_TRUE(e.positive_diagonal);
  EXPECT_EQ(choose_factorisation(e).method, "klu") << choose_factorisation(e).reason;
  EXPECT_EQ(chosen(grid(316, 2 + std::sin(0.3))), "cholmod");
}

Matrix solve_automatically(const SparseMatrix& m, const Matrix& b, std::vector<std::string>& remarks) {
  Signal signal;
  signal.shape = {m.rows(), m.cols(), true};
  signal.sparse = m;
  auto solver = make_linear_solver("auto", true, 1e-14);
  solver->analyse(signal);
  solver->factor(signal);
  Matrix x(b.rows(), b.cols());
  solver->solve(b, x);
  remarks = solver->remarks();
  return x;
}

// Symmetric with a positive diagonal, and enough work for CHOLMOD, but indefinite (the grid's
// adjacency shifted by 1 has eigenvalues on both sides of 0): CHOLMOD fails and UMFPACK solves it.
TEST(FactorisationChoice, AnIndefiniteCandidateForCholmodIsSolvedByUmfpack) {
  SparseMatrix m = grid(200, -3);
  const Matrix b = Matrix::Ones(m.rows(), 1);
  std::vector<std::string> remarks;
  const Matrix x = solve_automatically(m, b, remarks);
  Eigen::SparseLU<SparseMatrix> reference(m);
  const Matrix expected = reference.solve(b);
  EXPECT_LT((x - expected).norm() / expected.norm(), 1e-9);
  ASSERT_EQ(remarks.size(), 2u);
  EXPECT_EQ(remarks[0].rfind("factorisation cholmod (automatic)", 0), 0u) << remarks[0];
  EXPECT_EQ(remarks[1], "not positive definite at factorisation 1: UMFPACK from then on");
}

TEST(FactorisationChoice, TheCircuitSolvedByKluMatchesSparseLu) {
  const SparseMatrix m = circuit(20000);
  const Matrix b = Matrix::Random(m.rows(), 2);
  std::vector<std::string> remarks;
  const Matrix x = solve_automatically(m, b, remarks);
  Eigen::SparseLU<SparseMatrix> reference(m);
  EXPECT_LT((x - reference.solve(b)).norm() / x.norm(), 1e-10);
  ASSERT_EQ(remarks.size(), 1u);
  EXPECT_EQ(remarks[0].rfind("factorisation klu (automatic)", 0), 0u) << remarks[0];
}

}  // namespace
}  // namespace terminus
