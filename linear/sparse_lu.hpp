// LU of a sparse square matrix, real or complex: the Newton matrices of an implicit solver on
// a large sparse system, and solve's UMFPACK (linear/linear_solvers). The pattern is analysed once. KLU (SuiteSparse; block triangular
// form, then AMD or COLAMD) reuses the last pivot order while the pivot growth stays moderate,
// and pivots afresh when it does not; UMFPACK's multifrontal LU takes a nearly symmetric
// pattern with much fill and work (a large grid's; linear/factorisation_choice.hpp).
#pragma once

#include "core/value.hpp"

#include <complex>
#include <memory>

namespace terminus {

template <class Scalar>
class SparseLu {
 public:
  SparseLu();
  ~SparseLu();
  SparseLu(const SparseLu&) = delete;
  SparseLu& operator=(const SparseLu&) = delete;

  enum class Method { automatic, klu, umfpack };
  // The pattern (compressed, column-major), once, and the factorisation chosen for it (or the
  // one named). Throws std::runtime_error if the library cannot analyse it.
  void analyse(const SparseMatrix& pattern, Method method = Method::automatic);
  // Factors the matrix of the analysed pattern whose values (in its order) are `values`.
  // Returns false when the matrix is singular to working precision (a zero pivot); throws
  // std::runtime_error when KLU runs out of memory.
  bool factor(const Scalar* values);
  // x = A^-1 x with the last factorisation.
  void solve_in_place(Eigen::Matrix<Scalar, Eigen::Dynamic, 1>& x);
  // Nonzeros of L and U, for the summary.
  double factor_nonzeros() const;
  // UMFPACK's estimate of the last factorisation's reciprocal condition: the ratio of U's
  // smallest and largest diagonal magnitudes (rough); NaN for KLU.
  double rcond() const;
  // "KLU" or "UMFPACK", once analysed.
  const char* method() const;
  // KLU's refactorisations reuse the pivots of its last fresh factorisation: these are the
  // values that one was of (interleaved re, im for complex; empty for UMFPACK, or before any).
  // A run resumed from an operating point repivots at them, and then factors as the saved run
  // did, bitwise.
  std::vector<double> pivoted_values() const;
  void repivot(const std::vector<double>& values);

 private:
  struct Klu;
  struct Umfpack;
  std::unique_ptr<Klu> klu_;
  std::unique_ptr<Umfpack> umfpack_;
};

extern template class SparseLu<double>;
extern template class SparseLu<std::complex<double>>;

}  // namespace terminus
