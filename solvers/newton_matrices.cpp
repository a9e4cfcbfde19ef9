#include "solvers/newton_matrices.hpp"

#include "core/operating_point.hpp"
#include "core/sparsity.hpp"

#include <limits>

namespace terminus {

namespace {
constexpr double nan = std::numeric_limits<double>::quiet_NaN();
}

void NewtonMatrices::set_up(const Jacobian& j, Index states, std::function<void()> pause) {
  sparse_ = j.sparse;
  n_ = states;
  size_ = sparse_ ? j.values.rows() : j.dense.rows();
  pause_ = std::move(pause);
  k_.resize(0, 0);
  if (!sparse_) return;
  const SparseMatrix& p = j.values;
  diagonal_.resize(static_cast<size_t>(n_));
  for (Index i = 0; i < n_; ++i) diagonal_[static_cast<size_t>(i)] = value_index(p, i, i);
  e1_values_.resize(p.nonZeros());
  e2_values_.resize(static_cast<size_t>(p.nonZeros()));
  sparse_lu1_.analyse(p);
  sparse_lu2_.analyse(p);
}

void NewtonMatrices::operating_point(StateArchive& a) {
  std::vector<double> e1 = sparse_lu1_.pivoted_values(), e2 = sparse_lu2_.pivoted_values(), k = sparse_coupled_lu_.pivoted_values();
  a("pivoted_e1", e1);
  a("pivoted_e2", e2);
  a("pivoted_coupled", k);
  if (!a.restoring() || !sparse_) return;
  sparse_lu1_.repivot(e1);
  sparse_lu2_.repivot(e2);
  coupled_repivot_ = std::move(k);  // once K's pattern is built again (coupled_base)
}

void NewtonMatrices::factor(const Jacobian& j, double gamma_h, std::complex<double> alpha_beta_h) {
  if (!sparse_) {
    e1_ = -j.dense;
    e1_.diagonal().head(n_).array() += gamma_h;
    lu1_.compute(e1_, pause_);
    e2_ = (-j.dense).cast<std::complex<double>>();
    e2_.diagonal().head(n_).array() += alpha_beta_h;
    lu2_.compute(e2_, pause_);
    return;
  }
  const double* v = j.values.valuePtr();
  const Index nonzeros = j.values.nonZeros();
  for (Index e = 0; e < nonzeros; ++e) {
    e1_values_[e] = -v[e];
    e2_values_[static_cast<size_t>(e)] = -v[e];
  }
  for (Index i = 0; i < n_; ++i) {
    e1_values_[diagonal_[static_cast<size_t>(i)]] += gamma_h;
    e2_values_[static_cast<size_t>(diagonal_[static_cast<size_t>(i)])] += alpha_beta_h;
  }
  if (pause_) pause_();
  singular1_ = !sparse_lu1_.factor(e1_values_.data());
  if (pause_) pause_();
  singular2_ = !sparse_lu2_.factor(e2_values_.data());
}

void NewtonMatrices::solve_real(Vector& x) {
  if (!sparse_) return lu1_.solve_in_place(x);
  if (singular1_) {
    x.setConstant(nan);
    return;
  }
  sparse_lu1_.solve_in_place(x);
}

void NewtonMatrices::solve_complex(Eigen::VectorXcd& x) {
  if (!sparse_) return lu2_.solve_in_place(x);
  if (singular2_) {
    x.setConstant(nan);
    return;
  }
  sparse_lu2_.solve_in_place(x);
}

void NewtonMatrices::coupled_base(const Jacobian& j, const Eigen::Matrix3d& a_inverse_h) {
  const Index s = size_;
  if (!sparse_) {
    coupled_base_.setZero(3 * s, 3 * s);
    for (int i = 0; i < 3; ++i) {
      coupled_base_.block(i * s, i * s, s, s) = -j.dense;
      for (int k = 0; k < 3; ++k)
        for (Index q = 0; q < n_; ++q) coupled_base_(i * s + q, k * s + q) += a_inverse_h(i, k);
    }
    return;
  }
  if (k_.rows() == 0) {  // K's pattern, once: J's in each diagonal block, and M's in every block
    const SparseMatrix& p = j.values;
    std::vector<Eigen::Triplet<double, int>> entries;
    entries.reserve(static_cast<size_t>(3 * p.nonZeros() + 9 * n_));
    for (int i = 0; i < 3; ++i) {
      for (Index c = 0; c < p.outerSize(); ++c)
        for (SparseMatrix::InnerIterator it(p, c); it; ++it)
          entries.emplace_back(static_cast<int>(i * s + it.row()), static_cast<int>(i * s + c), 0.0);
      for (int k = 0; k < 3; ++k)
        for (Index q = 0; q < n_; ++q) entries.emplace_back(static_cast<int>(i * s + q), static_cast<int>(k * s + q), 0.0);
    }
    k_.resize(3 * s, 3 * s);
    k_.setFromTriplets(entries.begin(), entries.end());
    k_.makeCompressed();
    auto at = [&](Index r, Index c) { return value_index(k_, r, c); };
    for (int i = 0; i < 3; ++i) {
      k_of_j_[i].clear();
      for (Index c = 0; c < p.outerSize(); ++c)
        for (SparseMatrix::InnerIterator it(p, c); it; ++it) k_of_j_[i].push_back(at(i * s + it.row(), i * s + c));
      k_coordinate_[i].clear();
      for (Index q = n_; q < s; ++q) k_coordinate_[i].push_back(at(i * s + q, i * s + q));
    }
    k_mass_.resize(static_cast<size_t>(9 * n_));
    for (int i = 0; i < 3; ++i)
      for (int k = 0; k < 3; ++k)
        for (Index q = 0; q < n_; ++q) k_mass_[static_cast<size_t>((i * 3 + k) * n_ + q)] = at(i * s + q, k * s + q);
    sparse_coupled_lu_.analyse(k_);
    sparse_coupled_lu_.repivot(coupled_repivot_);
    coupled_repivot_.clear();
  }
  k_base_.setZero(k_.nonZeros());
  const double* v = j.values.valuePtr();
  for (int i = 0; i < 3; ++i)
    for (size_t e = 0; e < k_of_j_[i].size(); ++e) k_base_[k_of_j_[i][e]] = -v[e];
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k)
      for (Index q = 0; q < n_; ++q) k_base_[k_mass_[static_cast<size_t>((i * 3 + k) * n_ + q)]] += a_inverse_h(i, k);
}

void NewtonMatrices::factor_coupled(const std::array<Vector, 3>& slopes) {
  const Index s = size_, m = size_ - n_;
  if (!sparse_) {
    coupled_ = coupled_base_;
    for (int i = 0; i < 3; ++i)
      for (Index q = 0; q < m; ++q) coupled_(i * s + n_ + q, i * s + n_ + q) = -slopes[i][q];
    coupled_lu_.compute(coupled_, pause_);
    return;
  }
  Eigen::Map<Vector>(k_.valuePtr(), k_.nonZeros()) = k_base_;
  for (int i = 0; i < 3; ++i)
    for (Index q = 0; q < m; ++q) k_.valuePtr()[k_coordinate_[i][static_cast<size_t>(q)]] = -slopes[i][q];
  if (pause_) pause_();
  singular_coupled_ = !sparse_coupled_lu_.factor(k_.valuePtr());
}

void NewtonMatrices::solve_coupled(Vector& x) {
  if (!sparse_) return coupled_lu_.solve_in_place(x);
  if (singular_coupled_) {
    x.setConstant(nan);
    return;
  }
  sparse_coupled_lu_.solve_in_place(x);
}

}  // namespace terminus
