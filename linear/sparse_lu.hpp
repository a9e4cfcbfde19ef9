// LU of a sparse square matrix with KLU (SuiteSparse), real or complex: the Newton matrices
// of an implicit solver on a large sparse system. The pattern is analysed once (KLU's
// ordering: block triangular form, then AMD); a numeric factorisation reuses the last pivot
// order while the pivot growth stays moderate, and pivots afresh when it does not.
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

  // The pattern (compressed, column-major), once. Throws std::runtime_error if KLU cannot.
  void analyse(const SparseMatrix& pattern);
  // Factors the matrix of the analysed pattern whose values (in its order) are `values`.
  // Returns false when the matrix is singular to working precision (a zero pivot); throws
  // std::runtime_error when KLU runs out of memory.
  bool factor(const Scalar* values);
  // x = A^-1 x with the last factorisation.
  void solve_in_place(Eigen::Matrix<Scalar, Eigen::Dynamic, 1>& x);
  // Nonzeros of L and U, for the summary.
  double factor_nonzeros() const;

 private:
  struct Klu;
  std::unique_ptr<Klu> klu_;
};

extern template class SparseLu<double>;
extern template class SparseLu<std::complex<double>>;

}  // namespace terminus
