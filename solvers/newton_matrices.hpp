// The Newton matrices of a three-stage Radau IIA step on M y' = F(t, y), M = diag(I_n, 0), and
// their LU factors, dense or sparse as the Jacobian is (Hairer & Wanner IV.8):
//   E1 = gamma/h M - J (real) and E2 = (alpha + i beta)/h M - J (complex) for the simplified
//   iteration, and with square-root coordinates the coupled matrix of all three stages,
//   K = (h^-1 A^-1) (x) M - I (x) J with each stage's own slopes on the coordinates' diagonal.
// Dense: linear/blocked_lu (interruptible). Sparse: linear/sparse_lu (KLU, or UMFPACK for a
// grid's pattern) on the pattern of J (every diagonal entry in it), analysed once per run,
// with the complex interface for E2.
#pragma once

#include "core/solvers/implicit_system.hpp"
#include "linear/blocked_lu.hpp"
#include "linear/sparse_lu.hpp"

#include <array>
#include <complex>
#include <functional>
#include <vector>

namespace terminus {

class NewtonMatrices {
 public:
  // For J's form and pattern (fixed for the run) and n states; pause is called inside long
  // dense factorisations.
  void set_up(const Jacobian& j, Index states, std::function<void()> pause);
  bool sparse() const { return sparse_; }
  // The sparse factorisation E1 and E2 use: "KLU" or "UMFPACK" (linear/sparse_lu.hpp).
  const char* sparse_method() const { return sparse_lu1_.method(); }

  // E1 and E2 from J; a singular one makes its solves give NaN, which fails the iteration.
  void factor(const Jacobian& j, double gamma_h, std::complex<double> alpha_beta_h);
  void solve_real(Vector& x);
  void solve_complex(Eigen::VectorXcd& x);

  // K's part that stays through one coupled iteration, from J and h^-1 A^-1.
  void coupled_base(const Jacobian& j, const Eigen::Matrix3d& a_inverse_h);
  // K with stage i's constraint slopes dg/dw = slopes[i] on the coordinates' diagonal, factored.
  void factor_coupled(const std::array<Vector, 3>& slopes);
  void solve_coupled(Vector& x);

  // Sparse: the values KLU last pivoted at, per matrix (linear/sparse_lu.hpp); restored, each
  // LU is repivoted there, so that refactoring goes on as in the saved run.
  void operating_point(StateArchive& archive);

 private:
  bool sparse_ = false;
  Index n_ = 0, size_ = 0;
  std::function<void()> pause_;
  bool singular1_ = false, singular2_ = false, singular_coupled_ = false;
  // dense
  Matrix e1_, coupled_base_, coupled_;
  Eigen::MatrixXcd e2_;
  BlockedLu<double> lu1_, coupled_lu_;
  BlockedLu<std::complex<double>> lu2_;
  // sparse: E1's and E2's values in J's pattern, and K's pattern with where each part goes
  std::vector<Index> diagonal_;  // [i < n]: the index of J's (i, i) entry
  Vector e1_values_;
  std::vector<std::complex<double>> e2_values_;
  SparseLu<double> sparse_lu1_, sparse_coupled_lu_;
  SparseLu<std::complex<double>> sparse_lu2_;
  SparseMatrix k_;
  Vector k_base_;
  std::array<std::vector<Index>, 3> k_of_j_;        // [stage]: J's entry e goes to K's k_of_j_[i][e]
  std::vector<Index> k_mass_;                       // [(i*3 + j)*n + q]: K's (i s + q, j s + q)
  std::array<std::vector<Index>, 3> k_coordinate_;  // [stage][q]: K's coordinate diagonal
  std::vector<double> coupled_repivot_;             // restored: where K's LU last pivoted
};

}  // namespace terminus
