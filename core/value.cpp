#include "core/value.hpp"

namespace terminus {

std::string Shape::str() const {
  std::string s = std::to_string(rows) + "x" + std::to_string(cols);
  return sparse ? s + " sparse" : s;
}

void Signal::allocate(const Shape& s) {
  shape = s;
  if (s.sparse) {
    sparse.resize(s.rows, s.cols);
    own_.resize(0, 0);
  } else {
    own_.setZero(s.rows, s.cols);
  }
  data_ = own_.data();
}

bool Signal::all_finite() const {
  if (shape.sparse) {
    const double* v = sparse.valuePtr();
    for (Index i = 0; i < sparse.nonZeros(); ++i)
      if (!std::isfinite(v[i])) return false;
    return true;
  }
  return value().allFinite();
}

Matrix Signal::to_dense() const { return shape.sparse ? Matrix(sparse) : Matrix(value()); }

}  // namespace terminus
