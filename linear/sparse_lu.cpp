#include "linear/sparse_lu.hpp"

#include <klu.h>

#include <stdexcept>
#include <string>
#include <type_traits>

namespace terminus {

template <class Scalar>
struct SparseLu<Scalar>::Klu {
  static constexpr bool complex = !std::is_same_v<Scalar, double>;
  klu_common common;
  klu_symbolic* symbolic = nullptr;
  klu_numeric* numeric = nullptr;
  std::vector<int> p, i;
  int n = 0;

  void free_numeric() {
    if (!numeric) return;
    if constexpr (complex) klu_z_free_numeric(&numeric, &common);
    else klu_free_numeric(&numeric, &common);
  }
  ~Klu() {
    free_numeric();
    if (symbolic) klu_free_symbolic(&symbolic, &common);
  }
};

template <class Scalar>
SparseLu<Scalar>::SparseLu() : klu_(std::make_unique<Klu>()) {
  klu_defaults(&klu_->common);
}

template <class Scalar>
SparseLu<Scalar>::~SparseLu() = default;

namespace {
// The share of off-diagonal entries (i, j) whose (j, i) is in the pattern too.
double symmetric_fraction(const SparseMatrix& a) {
  const SparseMatrix t = a.transpose();
  long off = 0, matched = 0;
  for (Index c = 0; c < a.outerSize(); ++c) {
    SparseMatrix::InnerIterator x(a, c), y(t, c);  // column c of A and of A' (row c of A)
    for (; x; ++x) {
      if (x.row() == c) continue;
      ++off;
      while (y && y.row() < x.row()) ++y;
      matched += y && y.row() == x.row();
    }
  }
  return off == 0 ? 1.0 : static_cast<double>(matched) / static_cast<double>(off);
}
}  // namespace

template <class Scalar>
void SparseLu<Scalar>::analyse(const SparseMatrix& pattern) {
  Klu& k = *klu_;
  k.free_numeric();
  if (k.symbolic) klu_free_symbolic(&k.symbolic, &k.common);
  k.n = static_cast<int>(pattern.rows());
  // KLU's guide: AMD (on A + A') for a nearly symmetric pattern, COLAMD (on A'A) otherwise.
  // A ZNN's Newton matrix, whose rows z' = ... meet x' = z, is far from symmetric, and AMD's
  // fill there made its factorisations 6 to 9 times slower (examples/sparse/terminal_grid.tdl).
  k.common.ordering = symmetric_fraction(pattern) >= 0.5 ? 0 : 1;
  k.p.assign(pattern.outerIndexPtr(), pattern.outerIndexPtr() + pattern.outerSize() + 1);
  k.i.assign(pattern.innerIndexPtr(), pattern.innerIndexPtr() + pattern.nonZeros());
  k.symbolic = klu_analyze(k.n, k.p.data(), k.i.data(), &k.common);
  if (!k.symbolic) throw std::runtime_error("KLU could not analyse the Newton matrix (status " + std::to_string(k.common.status) + ")");
}

// With the last factorisation's pivot order first (klu_refactor: no search, a fraction of the
// time), kept while its reciprocal pivot growth stays above 1e-8 (KLU's rgrowth); otherwise,
// and the first time, with fresh partial pivoting.
template <class Scalar>
bool SparseLu<Scalar>::factor(const Scalar* values) {
  Klu& k = *klu_;
  // KLU's complex interface takes the values interleaved (re, im), as std::complex stores them.
  double* x = const_cast<double*>(reinterpret_cast<const double*>(values));
  if (k.numeric) {
    bool kept = false;
    if constexpr (Klu::complex) {
      kept = klu_z_refactor(k.p.data(), k.i.data(), x, k.symbolic, k.numeric, &k.common) &&
             klu_z_rgrowth(k.p.data(), k.i.data(), x, k.symbolic, k.numeric, &k.common);
    } else {
      kept = klu_refactor(k.p.data(), k.i.data(), x, k.symbolic, k.numeric, &k.common) &&
             klu_rgrowth(k.p.data(), k.i.data(), x, k.symbolic, k.numeric, &k.common);
    }
    if (kept && k.common.status == KLU_OK && k.common.rgrowth > 1e-8) return true;
    k.free_numeric();
  }
  if constexpr (Klu::complex) k.numeric = klu_z_factor(k.p.data(), k.i.data(), x, k.symbolic, &k.common);
  else k.numeric = klu_factor(k.p.data(), k.i.data(), x, k.symbolic, &k.common);
  if (k.common.status == KLU_OUT_OF_MEMORY)
    throw std::runtime_error("KLU ran out of memory factoring a " + std::to_string(k.n) + " x " + std::to_string(k.n) + " matrix with " +
                             std::to_string(k.p.back()) + " nonzeros");
  return k.numeric != nullptr && k.common.status == KLU_OK;
}

template <class Scalar>
void SparseLu<Scalar>::solve_in_place(Eigen::Matrix<Scalar, Eigen::Dynamic, 1>& x) {
  Klu& k = *klu_;
  double* b = reinterpret_cast<double*>(x.data());
  if constexpr (Klu::complex) klu_z_solve(k.symbolic, k.numeric, k.n, 1, b, &k.common);
  else klu_solve(k.symbolic, k.numeric, k.n, 1, b, &k.common);
}

template <class Scalar>
double SparseLu<Scalar>::factor_nonzeros() const {
  return klu_->numeric ? static_cast<double>(klu_->numeric->lnz) + static_cast<double>(klu_->numeric->unz) : 0.0;
}

template class SparseLu<double>;
template class SparseLu<std::complex<double>>;

}  // namespace terminus
