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

// A dense value where it is stored, as Context::in and Context::out give a signal's: a view of
// contiguous column-major storage, read and written in place (an Eigen::Map). A function that
// takes a signal's value takes a view; a matrix of one's own converts to one, without a copy.
// (A `const Matrix&` bound to a view would copy it.)
struct ConstView : Eigen::Map<const Matrix> {
  using Base = Eigen::Map<const Matrix>;
  ConstView(const double* data, Index rows, Index cols) : Base(data, rows, cols) {}
  ConstView(const Base& m) : Base(m) {}
  ConstView(const Eigen::Map<Matrix>& m) : Base(m.data(), m.rows(), m.cols()) {}
  ConstView(const Matrix& m) : Base(m.data(), m.rows(), m.cols()) {}
};
struct View : Eigen::Map<Matrix> {
  using Base = Eigen::Map<Matrix>;
  View(double* data, Index rows, Index cols) : Base(data, rows, cols) {}
  View(const Base& m) : Base(m) {}
  View(Matrix& m) : Base(m.data(), m.rows(), m.cols()) {}
  View(const View&) = default;
  using Base::operator=;  // assigning to a view writes its elements
  View& operator=(const View& o) {
    Base::operator=(o);
    return *this;
  }
};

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
