#include "linear/factorisation_choice.hpp"

#include "core/error.hpp"

#include <amd.h>

#include <algorithm>
#include <cstdio>
#include <vector>

namespace terminus {

// The share of off-diagonal entries (i, j) whose (j, i) is in the pattern too.
double pattern_symmetry(const SparseMatrix& a) {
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

FactorisationEstimate estimate_factorisation(const SparseMatrix& m) {
  FactorisationEstimate e;
  e.n = m.rows();
  e.nonzeros = m.nonZeros();
  const SparseMatrix transposed = m.transpose();
  const double scale = std::max(1.0, m.norm());
  e.symmetric = (m - transposed).norm() <= 1e-14 * scale;
  e.positive_diagonal = e.n > 0 && m.diagonal().minCoeff() > 0;
  SparseMatrix compressed = m;
  compressed.makeCompressed();
  std::vector<int> order(static_cast<size_t>(e.n));
  double control[AMD_CONTROL], info[AMD_INFO];
  amd_defaults(control);
  const int status = amd_order(static_cast<int>(e.n), compressed.outerIndexPtr(), compressed.innerIndexPtr(), order.data(), control, info);
  if (status != AMD_OK && status != AMD_OK_BUT_JUMBLED) throw BlockFault("AMD could not order the matrix (status " + std::to_string(status) + ")");
  e.factor_nonzeros = info[AMD_LNZ];
  e.fill = e.factor_nonzeros / std::max(1.0, info[AMD_NZ_A_PLUS_AT] / 2);
  e.flops = info[AMD_NMULTSUBS_LDL];
  return e;
}

FactorisationChoice choose_factorisation(const FactorisationEstimate& e) {
  char work[160];
  std::snprintf(work, sizeof work, "n = %ld, AMD estimates %.3g entries in L (fill %.2g) and %.3g multiply-subtracts", static_cast<long>(e.n),
                e.factor_nonzeros, e.fill, e.flops);
  const bool spd_candidate = e.symmetric && e.positive_diagonal;
  const std::string kind = spd_candidate ? ", symmetric with a positive diagonal" : e.symmetric ? ", symmetric without a positive diagonal" : ", not symmetric";
  if (e.fill < supernodal_from_fill) return {"klu", std::string(work) + kind + ": little fill, where KLU's left-looking LU is fastest"};
  if (e.flops < (spd_candidate ? cholmod_from_flops : umfpack_from_flops))
    return {"klu", std::string(work) + kind + ": little work, where KLU's left-looking LU is fastest"};
  if (spd_candidate) return {"cholmod", std::string(work) + kind + ": supernodal Cholesky (UMFPACK if it is not positive definite)"};
  return {"umfpack", std::string(work) + kind + ": UMFPACK's multifrontal LU, BLAS-3 on dense fronts"};
}

}  // namespace terminus
