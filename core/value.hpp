// Values carried by signals: real matrices, dense or sparse (pattern fixed at compile time).
#pragma once

#include <Eigen/Dense>
#include <Eigen/SparseCore>

#include <string>

namespace terminus {

using Index = Eigen::Index;
using Matrix = Eigen::MatrixXd;
using Vector = Eigen::VectorXd;
using SparseMatrix = Eigen::SparseMatrix<double>;  // column-major, as SuiteSparse wants

// The shape of a signal. A scalar is 1x1, a vector n x 1.
struct Shape {
  Index rows = 0;
  Index cols = 0;
  bool sparse = false;

  static Shape dense(Index r, Index c) { return {r, c, false}; }
  static Shape scalar() { return {1, 1, false}; }

  Index size() const { return rows * cols; }
  bool is_scalar() const { return rows == 1 && cols == 1; }
  bool is_square() const { return rows == cols; }
  bool same_size(const Shape& o) const { return rows == o.rows && cols == o.cols; }
  bool operator==(const Shape&) const = default;

  // "2x3", or "4x4 sparse"
  std::string str() const;
};

// The storage of one signal: the dense or the sparse member is used, per shape.
struct Signal {
  Shape shape;
  Matrix dense;
  SparseMatrix sparse;

  void allocate(const Shape& s);
  bool all_finite() const;
  // The value as a dense matrix (a copy for sparse signals; used off the hot path).
  Matrix to_dense() const;
};

}  // namespace terminus
