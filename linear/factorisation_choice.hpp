// The automatic choice of a sparse factorisation (solve's method = "auto"), from the matrix
// itself: its symmetry and AMD's estimate of the work of factoring it (Amestoy, Davis and
// Duff, SIAM J. Matrix Anal. Appl. 17(4), 1996). Little work: KLU, whose left-looking LU has
// the least overhead per entry (circuit-like matrices, Davis and Palamadai Natarajan, ACM TOMS
// 37(3), 2010). Much work: a supernodal factorisation that runs at BLAS-3 speed on dense
// fronts, CHOLMOD for a symmetric matrix with a positive diagonal (the candidate for SPD),
// UMFPACK otherwise (2-D and 3-D grids).
#pragma once

#include "core/value.hpp"

#include <string>

namespace terminus {

struct FactorisationEstimate {
  Index n = 0, nonzeros = 0;
  double factor_nonzeros = 0;  // of L, under AMD's ordering of A + A^T
  double fill = 0;             // factor_nonzeros over the entries of A + A^T's strict lower triangle
  double flops = 0;            // multiply-subtracts of the LDL^T factorisation of that ordering
  bool symmetric = false;      // numerically, to a relative 1e-14
  bool positive_diagonal = false;
};

// A matrix whose factor fills in at least this many times its strict lower triangle, and that is
// estimated to take at least as many multiply-subtracts as below, is given to a supernodal
// factorisation; otherwise to KLU. A circuit fills in little even where AMD counts much work
// in a few dense columns, and KLU (with its block triangular form) is much the faster there
// (the benchmark's circuit of 10^5 nodes: fill 2.2, 1.3e7 multiply-subtracts, KLU 12 times as fast as UMFPACK).
inline constexpr double supernodal_from_fill = 4;
// The work thresholds: Calibrated on 2-D grids of 2,500 to 10^6 unknowns
// (BENCHMARKS.md, "The automatic factorisation"): CHOLMOD overtakes KLU between 1.7e7 and 5.5e7
// (the grid of 4 10^4 unknowns), UMFPACK between 3.5e6 and 1.2e7 (the grid of 10^4).
inline constexpr double cholmod_from_flops = 5e7;
inline constexpr double umfpack_from_flops = 1e7;
// An implicit solver's Newton matrices (linear/sparse_lu.hpp: a real E1 and a complex E2 on one
// pattern, refactored many times) go to UMFPACK from more work: on the heat equation of a 2-D
// grid under radau5 KLU was the faster at 22,500 unknowns (2e7 multiply-subtracts; 1.43 against
// 1.9 s for the run) and UMFPACK at 10^5 (2.7e8; 9.9 against 16.5 s).
inline constexpr double newton_umfpack_from_flops = 1e8;

FactorisationEstimate estimate_factorisation(const SparseMatrix& m);

// The share of a pattern's off-diagonal entries (i, j) whose (j, i) is in it too (1 for a
// symmetric pattern): KLU's and UMFPACK's rule for an ordering of A + A' is a share of 0.5.
double pattern_symmetry(const SparseMatrix& a);

struct FactorisationChoice {
  std::string method;  // "klu", "umfpack" or "cholmod"
  std::string reason;  // why, in one sentence, for the summaries
};

FactorisationChoice choose_factorisation(const FactorisationEstimate& e);

}  // namespace terminus
