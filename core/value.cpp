#include "core/value.hpp"

#include <cmath>
#include <cstdint>
#include <cstring>

namespace terminus {

namespace {

// Every element finite, that is its exponent's bits not all ones (IEEE 754): e + 2^52 reaches the
// sign bit exactly where they are. Integer operations that the compiler vectorises, with no
// branch and no chain of floating-point additions.
bool exponents_finite(const double* x, Index n) {
  constexpr std::uint64_t exponent = 0x7ff0000000000000u, exponent_unit = 0x0010000000000000u;
  constexpr Index lanes = 8;  // independent accumulators, so that the loop is not one chain of ORs
  std::uint64_t reached[lanes] = {};
  const Index whole = n - n % lanes;
  for (Index i = 0; i < whole; i += lanes)
    for (Index j = 0; j < lanes; ++j) {
      std::uint64_t bits;
      std::memcpy(&bits, x + i + j, sizeof bits);
      reached[j] |= (bits & exponent) + exponent_unit;
    }
  for (Index i = whole; i < n; ++i) {
    std::uint64_t bits;
    std::memcpy(&bits, x + i, sizeof bits);
    reached[0] |= (bits & exponent) + exponent_unit;
  }
  std::uint64_t any = 0;
  for (std::uint64_t r : reached) any |= r;
  return (any >> 63) == 0;
}

}  // namespace

// A NaN or an Inf makes any sum it is in NaN or Inf, so a finite sum (one addition an element,
// in independent lanes the compiler vectorises) shows every element finite; a sum that is not,
// which finite elements can also give by overflowing, is decided element by element. Eigen's
// allFinite() tests element by element and took a third of an evaluation of x' = -x.
bool all_finite(ConstView v) {
  constexpr Index lanes = 16;
  const double* x = v.data();
  const Index n = v.size(), whole = n - n % lanes;
  if (n < 4 * lanes) return exponents_finite(x, n);  // a few elements: the lanes' set-up would cost more
  double sum[lanes] = {};
  for (Index i = 0; i < whole; i += lanes)
    for (Index j = 0; j < lanes; ++j) sum[j] += x[i + j];
  for (Index i = whole; i < n; ++i) sum[0] += x[i];
  double total = 0;
  for (double s : sum) total += s * 0.0;  // 0 where every lane is finite, NaN where one is not
  return total == 0.0 || exponents_finite(x, n);
}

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
  return terminus::all_finite(value());
}

Matrix Signal::to_dense() const { return shape.sparse ? Matrix(sparse) : Matrix(value()); }

}  // namespace terminus
