// all_finite (core/value.cpp), the run's check of dx/dt, against std::isfinite element by
// element: every length up to past its lanes, a NaN, an Inf or a -Inf at every position, and
// finite values whose sum overflows (which the fast path alone would call not finite).
#include "core/value.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace terminus {
namespace {

bool each_finite(const Vector& v) {
  for (Index i = 0; i < v.size(); ++i)
    if (!std::isfinite(v[i])) return false;
  return true;
}

TEST(AllFinite, AgreesWithIsfiniteAtEveryLengthAndPosition) {
  const double bad[] = {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                        -std::numeric_limits<double>::infinity()};
  // Short vectors are tested element by element, long ones by their sum first: both paths.
  std::vector<Index> lengths;
  for (Index n = 0; n <= 40; ++n) lengths.push_back(n);
  for (Index n : {63, 64, 65, 79, 100, 129, 1000}) lengths.push_back(n);
  for (Index n : lengths) {
    Vector v = Vector::LinSpaced(n, -3.0, 5.0);
    ASSERT_TRUE(all_finite(v)) << "n = " << n;
    for (Index at = 0; at < n; ++at)
      for (double b : bad) {
        Vector w = v;
        w[at] = b;
        ASSERT_EQ(all_finite(w), each_finite(w)) << "n = " << n << ", " << b << " at " << at;
        ASSERT_FALSE(all_finite(w));
      }
  }
}

TEST(AllFinite, FiniteValuesWhoseSumOverflowsAreFinite) {
  const double big = std::numeric_limits<double>::max();
  for (Index n : {2, 17, 33, 64, 100, 1000}) {
    Vector v = Vector::Constant(n, big);  // every lane's sum is Inf
    EXPECT_TRUE(all_finite(v)) << "n = " << n;
    v[n / 2] = -std::numeric_limits<double>::infinity();
    EXPECT_FALSE(all_finite(v)) << "n = " << n;
    v[n / 2] = std::numeric_limits<double>::denorm_min();
    v[0] = -big;
    EXPECT_TRUE(all_finite(v)) << "n = " << n;
  }
}

}  // namespace
}  // namespace terminus
