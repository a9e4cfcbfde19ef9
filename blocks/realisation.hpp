// A SISO transfer function num/den (coefficients by descending powers of s, or of z) as a
// state-space system in controllable canonical form (Franklin, Powell & Emami-Naeini, 7.4):
// the same matrices serve transfer_fcn and discrete_transfer_fcn.
#pragma once

#include "core/error.hpp"
#include "core/params.hpp"
#include "core/value.hpp"

#include <utility>
#include <vector>

namespace terminus {

struct Realisation {
  Matrix a, b, c, d;
};

inline Realisation controllable_canonical(const Matrix& num_in, const Matrix& den_in, const char* num_name = "num",
                                          const char* den_name = "den") {
  Vector num = num_in.reshaped(), den = den_in.reshaped();
  Index lead = 0;
  while (lead < den.size() && den(lead) == 0) ++lead;
  if (lead == den.size()) throw ParameterError(den_name, std::string("parameter '") + den_name + "' must not be all zero");
  den = den.segment(lead, den.size() - lead).eval();
  const Index n = den.size() - 1;
  if (num.size() > den.size())
    throw ParameterError(num_name, std::string("the transfer function must be proper: ") + num_name + " no longer than " + den_name);
  if (n == 0) throw ParameterError(den_name, std::string(den_name) + " must have degree at least 1 (use gain for a constant)");
  Vector b = Vector::Zero(n + 1);
  b.tail(num.size()) = num;
  b /= den(0);
  Vector a = den / den(0);
  Realisation r;
  r.a = Matrix::Zero(n, n);
  for (Index i = 0; i + 1 < n; ++i) r.a(i, i + 1) = 1;
  for (Index j = 0; j < n; ++j) r.a(n - 1, j) = -a(n - j);
  r.b = Matrix::Zero(n, 1);
  r.b(n - 1, 0) = 1;
  r.c = Matrix(1, n);
  for (Index j = 0; j < n; ++j) r.c(0, j) = b(n - j) - a(n - j) * b(0);
  r.d = Matrix::Constant(1, 1, b(0));
  return r;
}

// A linear system's A, B, C, D and initial state, checked against each other (state_space and
// discrete_state_space): D defaults to 0, a scalar initial value fills the state.
struct LinearSystem {
  Matrix a, b, c, d, initial;
  bool direct = false;  // D is non-zero: u feeds through
};

inline LinearSystem checked_linear_system(Realisation r, const Params& p) {
  LinearSystem s{std::move(r.a), std::move(r.b), std::move(r.c), std::move(r.d), Matrix()};
  const Index n = s.a.rows();
  if (s.a.cols() != n) throw ParameterError("A", "parameter 'A' must be square");
  if (s.b.rows() != n) throw ParameterError("B", "parameter 'B' must have as many rows as A");
  if (s.c.cols() != n) throw ParameterError("C", "parameter 'C' must have as many columns as A");
  if (s.d.size() == 0) s.d = Matrix::Zero(s.c.rows(), s.b.cols());
  if (s.d.rows() != s.c.rows() || s.d.cols() != s.b.cols()) throw ParameterError("D", "parameter 'D' must be (rows of C) x (columns of B)");
  s.initial = p.matrix("initial", Matrix::Zero(n, 1));
  if (s.initial.size() == 1 && n != 1) s.initial = Matrix::Constant(n, 1, s.initial(0, 0));
  if (s.initial.rows() != n || s.initial.cols() != 1) throw ParameterError("initial", "parameter 'initial' must be a vector of the state's size");
  s.direct = !s.d.isZero(0.0);
  return s;
}

// Their parameters' documentation; `initial` says which x it is, x(0) or x[0].
inline std::vector<ParamDoc> linear_system_parameters(const char* initial) {
  return {{"A", "", "n x n"}, {"B", "", "n x m"}, {"C", "", "p x n"}, {"D", "0", "p x m"}, {"initial", "0", initial}};
}

}  // namespace terminus
