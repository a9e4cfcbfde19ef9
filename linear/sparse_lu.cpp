#include "linear/sparse_lu.hpp"

#include "linear/factorisation_choice.hpp"

#include <klu.h>
#include <umfpack.h>

#include <algorithm>
#include <limits>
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
  std::vector<Scalar> pivoted;  // the values of the last fresh factorisation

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

// UMFPACK's multifrontal LU (real: umfpack_di_*, complex: umfpack_zi_* with the values
// interleaved, "packed", as std::complex stores them); each factorisation is a fresh one, without
// iterative refinement (the solve then needs only the factors). Nested dissection (METIS): on a
// 2-D grid of 10^6 unknowns 16.7 s a factorisation, where AMD takes 41-45 s
// (tests/benchmarks/sparse_scaling.cpp). UMFPACK's own rule for the strategy, with the pattern's
// symmetry measured here: symmetric (an ordering of A + A' and pivots on the diagonal) where at
// least half the off-diagonal entries have their transposed partner and the diagonal is full; its
// automatic choice took the unsymmetric one on that grid (381 ms against 443 at 10^5).
template <class Scalar>
struct SparseLu<Scalar>::Umfpack {
  static constexpr bool complex = !std::is_same_v<Scalar, double>;
  double control[UMFPACK_CONTROL], info[UMFPACK_INFO];
  void *symbolic = nullptr, *numeric = nullptr;
  std::vector<int> p, i, work_int;
  std::vector<double> work;
  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> rhs;
  const Scalar* values = nullptr;  // the last factored
  int n = 0;

  Umfpack() {
    if constexpr (complex) umfpack_zi_defaults(control);
    else umfpack_di_defaults(control);
    control[UMFPACK_IRSTEP] = 0;
    control[UMFPACK_ORDERING] = UMFPACK_ORDERING_METIS;
  }
  static bool full_diagonal(const SparseMatrix& a) {
    for (Index j = 0; j < a.cols(); ++j) {
      bool found = false;
      for (SparseMatrix::InnerIterator e(a, j); e && !found; ++e) found = e.row() == j;
      if (!found) return false;
    }
    return true;
  }
  void free_numeric() {
    if (!numeric) return;
    if constexpr (complex) umfpack_zi_free_numeric(&numeric);
    else umfpack_di_free_numeric(&numeric);
  }
  ~Umfpack() {
    free_numeric();
    if (!symbolic) return;
    if constexpr (complex) umfpack_zi_free_symbolic(&symbolic);
    else umfpack_di_free_symbolic(&symbolic);
  }
  void analyse(const SparseMatrix& pattern) {
    n = static_cast<int>(pattern.rows());
    p.assign(pattern.outerIndexPtr(), pattern.outerIndexPtr() + pattern.outerSize() + 1);
    i.assign(pattern.innerIndexPtr(), pattern.innerIndexPtr() + pattern.nonZeros());
    control[UMFPACK_STRATEGY] = full_diagonal(pattern) && pattern_symmetry(pattern) >= 0.5 ? UMFPACK_STRATEGY_SYMMETRIC : UMFPACK_STRATEGY_UNSYMMETRIC;
    int status = 0;
    if constexpr (complex) status = umfpack_zi_symbolic(n, n, p.data(), i.data(), nullptr, nullptr, &symbolic, control, info);
    else status = umfpack_di_symbolic(n, n, p.data(), i.data(), nullptr, &symbolic, control, info);
    if (status != UMFPACK_OK) throw std::runtime_error("UMFPACK could not analyse the matrix (status " + std::to_string(status) + ")");
    work_int.resize(static_cast<size_t>(n));
    work.resize(static_cast<size_t>(10 * n));
  }
  bool factor(const Scalar* x) {
    free_numeric();
    const double* v = reinterpret_cast<const double*>(x);
    int status = 0;
    if constexpr (complex) status = umfpack_zi_numeric(p.data(), i.data(), v, nullptr, symbolic, &numeric, control, info);
    else status = umfpack_di_numeric(p.data(), i.data(), v, symbolic, &numeric, control, info);
    if (status == UMFPACK_ERROR_out_of_memory)
      throw std::runtime_error("UMFPACK ran out of memory factoring a " + std::to_string(n) + " x " + std::to_string(n) + " matrix with " +
                               std::to_string(p.back()) + " nonzeros");
    values = x;
    return status == UMFPACK_OK;
  }
  void solve_in_place(Eigen::Matrix<Scalar, Eigen::Dynamic, 1>& x) {
    rhs = x;
    const double* v = reinterpret_cast<const double*>(values);
    double* out = reinterpret_cast<double*>(x.data());
    const double* b = reinterpret_cast<const double*>(rhs.data());
    if constexpr (complex)
      umfpack_zi_wsolve(UMFPACK_A, p.data(), i.data(), v, nullptr, out, nullptr, b, nullptr, numeric, control, info, work_int.data(), work.data());
    else
      umfpack_di_wsolve(UMFPACK_A, p.data(), i.data(), v, out, b, numeric, control, info, work_int.data(), work.data());
  }
};

template <class Scalar>
SparseLu<Scalar>::SparseLu() : klu_(std::make_unique<Klu>()) {
  klu_defaults(&klu_->common);
}

template <class Scalar>
SparseLu<Scalar>::~SparseLu() = default;


// Automatically KLU, unless the pattern is nearly symmetric and AMD estimates much fill and
// work for it (a large 2-D or 3-D grid): then UMFPACK. A ZNN's Newton matrix, far from
// symmetric, stays with KLU and COLAMD (below).
template <class Scalar>
void SparseLu<Scalar>::analyse(const SparseMatrix& pattern, Method method) {
  umfpack_.reset();
  klu_->free_numeric();
  if (klu_->symbolic) klu_free_symbolic(&klu_->symbolic, &klu_->common);
  const double symmetry = pattern_symmetry(pattern);
  if (method == Method::automatic && symmetry >= 0.5) {
    SparseMatrix ones = pattern;
    for (Index e = 0; e < ones.nonZeros(); ++e) ones.valuePtr()[e] = 1;
    const FactorisationEstimate e = estimate_factorisation(ones);
    if (e.fill >= supernodal_from_fill && e.flops >= newton_umfpack_from_flops) method = Method::umfpack;
  }
  if (method == Method::umfpack) {
    umfpack_ = std::make_unique<Umfpack>();
    umfpack_->analyse(pattern);
    return;
  }
  Klu& k = *klu_;
  k.n = static_cast<int>(pattern.rows());
  // KLU's guide: AMD (on A + A') for a nearly symmetric pattern, COLAMD (on A'A) otherwise.
  // A ZNN's Newton matrix, whose rows z' = ... meet x' = z, is far from symmetric, and AMD's
  // fill there made its factorisations 6 to 9 times slower (examples/sparse/terminal_grid.tdl).
  k.common.ordering = symmetry >= 0.5 ? 0 : 1;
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
  if (umfpack_) return umfpack_->factor(values);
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
  k.pivoted.assign(values, values + k.p.back());
  if (k.common.status == KLU_OUT_OF_MEMORY)
    throw std::runtime_error("KLU ran out of memory factoring a " + std::to_string(k.n) + " x " + std::to_string(k.n) + " matrix with " +
                             std::to_string(k.p.back()) + " nonzeros");
  return k.numeric != nullptr && k.common.status == KLU_OK;
}

template <class Scalar>
std::vector<double> SparseLu<Scalar>::pivoted_values() const {
  if (umfpack_ || klu_->pivoted.empty()) return {};
  const double* v = reinterpret_cast<const double*>(klu_->pivoted.data());
  return std::vector<double>(v, v + klu_->pivoted.size() * (Klu::complex ? 2 : 1));
}

template <class Scalar>
void SparseLu<Scalar>::repivot(const std::vector<double>& values) {
  if (umfpack_ || values.empty()) return;
  const size_t count = values.size() / (Klu::complex ? 2 : 1);
  if (count != static_cast<size_t>(klu_->p.back())) throw std::invalid_argument("SparseLu::repivot: values of another pattern");
  std::vector<Scalar> x(count);
  std::copy(values.begin(), values.end(), reinterpret_cast<double*>(x.data()));
  klu_->free_numeric();
  factor(x.data());
}

template <class Scalar>
void SparseLu<Scalar>::solve_in_place(Eigen::Matrix<Scalar, Eigen::Dynamic, 1>& x) {
  if (umfpack_) return umfpack_->solve_in_place(x);
  Klu& k = *klu_;
  double* b = reinterpret_cast<double*>(x.data());
  if constexpr (Klu::complex) klu_z_solve(k.symbolic, k.numeric, k.n, 1, b, &k.common);
  else klu_solve(k.symbolic, k.numeric, k.n, 1, b, &k.common);
}

template <class Scalar>
double SparseLu<Scalar>::factor_nonzeros() const {
  if (umfpack_) return umfpack_->numeric ? umfpack_->info[UMFPACK_LNZ] + umfpack_->info[UMFPACK_UNZ] : 0.0;
  return klu_->numeric ? static_cast<double>(klu_->numeric->lnz) + static_cast<double>(klu_->numeric->unz) : 0.0;
}

template <class Scalar>
double SparseLu<Scalar>::rcond() const {
  return umfpack_ && umfpack_->numeric ? umfpack_->info[UMFPACK_RCOND] : std::numeric_limits<double>::quiet_NaN();
}

template <class Scalar>
const char* SparseLu<Scalar>::method() const {
  return umfpack_ ? "UMFPACK" : "KLU";
}

template class SparseLu<double>;
template class SparseLu<std::complex<double>>;

}  // namespace terminus
