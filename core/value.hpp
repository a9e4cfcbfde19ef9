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
  ConstView(const Vector& v) : Base(v.data(), v.size(), 1) {}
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

// Whether every element is finite: the hot path's test (the run's check of dx/dt), a few vectorised
// integer operations an element where Eigen's allFinite() tests element by element (core/value.cpp).
bool all_finite(ConstView v);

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

// The storage of one signal: the dense value or the sparse one is used, per shape.
//
// The dense value is read and written through value(), a view of where it is: the signal's own
// storage, or a slice of the state or of dx/dt that the engine lends it while it evaluates (an
// integrator's output is its state; the one input of an integrator, where the integrator is its
// only reader, is the state's derivative: core/shared_buffers.cpp).
class Signal {
 public:
  Shape shape;
  SparseMatrix sparse;

  Signal() = default;
  // A signal stays where it was made: the contexts that read it hold its address.
  Signal(const Signal&) = delete;
  Signal& operator=(const Signal&) = delete;

  void allocate(const Shape& s);
  ConstView value() const { return {data_, own_.rows(), own_.cols()}; }
  View value() { return {data_, own_.rows(), own_.cols()}; }
  bool all_finite() const;
  // The value as a dense matrix (a copy for sparse signals; used off the hot path).
  Matrix to_dense() const;

  // The engine's: lends the signal storage of someone else's, of the value's size, or gives
  // it back its own, with the value it holds now (keep) or the one its own storage held.
  void borrow(double* data) { data_ = data; }
  void own(bool keep = true) {
    if (owns_value()) return;
    if (keep) own_ = Eigen::Map<const Matrix>(data_, own_.rows(), own_.cols());
    data_ = own_.data();
  }
  bool owns_value() const { return data_ == own_.data(); }

 private:
  Matrix own_;
  double* data_ = nullptr;
};

}  // namespace terminus
