// Sparse matrices built directly (not through the language) for the factorisation tests and
// benchmarks: a 2-D grid and a circuit's nodal matrix.
#pragma once

#include "core/value.hpp"

#include <algorithm>
#include <random>
#include <vector>

namespace terminus::test_matrices {

// The 2-D grid Laplacian of k x k unknowns (5-point), plus shift I, plus skew times a first
// difference (the benchmark's nonsymmetric convection term) when skew != 0.
inline SparseMatrix grid(int k, double shift, double skew = 0) {
  std::vector<Eigen::Triplet<double, int>> t;
  const int n = k * k;
  for (int i = 0; i < k; ++i)
    for (int j = 0; j < k; ++j) {
      const int r = i * k + j;
      t.emplace_back(r, r, 4 + shift + skew);
      if (j > 0) t.emplace_back(r, r - 1, -1 - skew);
      if (j + 1 < k) t.emplace_back(r, r + 1, -1);
      if (i > 0) t.emplace_back(r, r - k, -1);
      if (i + 1 < k) t.emplace_back(r, r + k, -1);
    }
  SparseMatrix m(n, n);
  m.setFromTriplets(t.begin(), t.end());
  m.makeCompressed();
  return m;
}

// A circuit's nodal matrix: a random tree of resistors (each node tied to an earlier one), a
// conductance to ground at every node, and a few voltage-controlled current sources, which
// make it nonsymmetric. Little fill under any good ordering.
inline SparseMatrix circuit(int n) {
  std::mt19937 random(7);
  std::vector<Eigen::Triplet<double, int>> t;
  std::vector<double> diagonal(static_cast<size_t>(n), 0.01);
  for (int node = 1; node < n; ++node) {
    const int parent = std::uniform_int_distribution<int>(std::max(0, node - 50), node - 1)(random);
    const double g = std::uniform_real_distribution<double>(0.1, 10)(random);
    t.emplace_back(node, parent, -g);
    t.emplace_back(parent, node, -g);
    diagonal[static_cast<size_t>(node)] += g;
    diagonal[static_cast<size_t>(parent)] += g;
  }
  for (int source = 0; source < n / 100; ++source)
    t.emplace_back(std::uniform_int_distribution<int>(0, n - 1)(random), std::uniform_int_distribution<int>(0, n - 1)(random), 0.05);
  for (int i = 0; i < n; ++i) t.emplace_back(i, i, diagonal[static_cast<size_t>(i)]);
  SparseMatrix m(n, n);
  m.setFromTriplets(t.begin(), t.end());
  m.makeCompressed();
  return m;
}

}  // namespace terminus::test_matrices
