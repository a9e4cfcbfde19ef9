#include "linear/dense_lu.hpp"

#include "core/error.hpp"
#include "linear/blocked_lu.hpp"

#include <cstdio>

namespace terminus {

std::string singular_message(double rcond) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "matrix is singular (rcond %.2g)", rcond);
  return buf;
}

namespace {

// N: Eigen's compile-time order, or Eigen::Dynamic.
template <int N>
class PivotedLu final : public DenseLu {
  using Square = Eigen::Matrix<double, N, N>;
  using Column = Eigen::Matrix<double, N, 1>;

 public:
  PivotedLu(Index n, double rcond_min) : lu_(n), n_(n), rcond_min_(rcond_min) {}
  void factor(ConstView m, const std::function<void()>& = {}) override {
    if constexpr (N == Eigen::Dynamic) lu_.compute(m);
    else lu_.compute(Eigen::Map<const Square>(m.data()));
    if (n_ == 0) return;
    rcond_ = reciprocal_condition(lu_);
    if (!(rcond_ >= rcond_min_)) throw BlockFault(singular_message(rcond_));
  }
  void solve(ConstView rhs, View x) const override {
    if constexpr (N == Eigen::Dynamic) {
      x.noalias() = lu_.solve(rhs);
    } else {
      // column by column: Eigen unrolls the triangular solves for a fixed-size vector only
      for (Index j = 0; j < rhs.cols(); ++j)
        Eigen::Map<Column>(x.col(j).data()) = lu_.solve(Eigen::Map<const Column>(rhs.col(j).data()));
    }
  }
  void inverse(View x) const override { x = lu_.inverse(); }
  double rcond() const override { return rcond_; }
  int determinant_sign() const override {
    if (n_ == 0) return 1;
    int sign = static_cast<int>(lu_.permutationP().determinant());
    for (Index i = 0; i < n_; ++i) {
      const double p = lu_.matrixLU()(i, i);
      if (p == 0) return 0;
      if (p < 0) sign = -sign;
    }
    return sign;
  }

 private:
  Eigen::PartialPivLU<Square> lu_;
  Index n_;
  double rcond_min_, rcond_ = 1;
};

// From order 256 on, where one factorisation takes milliseconds to seconds: the blocked LU,
// which pauses for an interrupt, and Higham's estimate of the condition.
constexpr Index interruptible_from = 256;
class InterruptibleLu final : public DenseLu {
 public:
  explicit InterruptibleLu(double rcond_min) : rcond_min_(rcond_min) {}
  void factor(ConstView m, const std::function<void()>& pause = {}) override {
    lu_.compute(m, pause);
    rcond_ = pivot_ratio(lu_.packed().diagonal());
    if (rcond_ > 0 && rcond_ < estimate_condition_below) rcond_ = lu_.reciprocal_condition(m.cwiseAbs().colwise().sum().maxCoeff());
    if (!(rcond_ >= rcond_min_)) throw BlockFault(singular_message(rcond_));
  }
  void solve(ConstView rhs, View x) const override {
    x = rhs;
    lu_.solve_in_place(x);
  }
  void inverse(View x) const override {
    x.setIdentity(lu_.size(), lu_.size());
    lu_.solve_in_place(x);
  }
  double rcond() const override { return rcond_; }
  int determinant_sign() const override {
    int sign = 1;
    for (Index i = 0; i < lu_.size(); ++i) {
      const double p = lu_.packed()(i, i);
      if (p == 0) return 0;
      if ((p < 0) != (lu_.transpositions()[static_cast<size_t>(i)] != i)) sign = -sign;
    }
    return sign;
  }

 private:
  BlockedLu<double> lu_;
  double rcond_min_, rcond_ = 1;
};

}  // namespace

DenseLuKind dense_lu_kind(Index n) {
  return n >= 1 && n <= 6 ? DenseLuKind::fixed : n < interruptible_from ? DenseLuKind::dynamic : DenseLuKind::blocked;
}

std::unique_ptr<DenseLu> make_dense_lu(Index n, double rcond_min) {
  if (dense_lu_kind(n) == DenseLuKind::blocked) return std::make_unique<InterruptibleLu>(rcond_min);
  if (dense_lu_kind(n) == DenseLuKind::dynamic) return std::make_unique<PivotedLu<Eigen::Dynamic>>(n, rcond_min);
  switch (n) {
    case 1: return std::make_unique<PivotedLu<1>>(n, rcond_min);
    case 2: return std::make_unique<PivotedLu<2>>(n, rcond_min);
    case 3: return std::make_unique<PivotedLu<3>>(n, rcond_min);
    case 4: return std::make_unique<PivotedLu<4>>(n, rcond_min);
    case 5: return std::make_unique<PivotedLu<5>>(n, rcond_min);
    case 6: return std::make_unique<PivotedLu<6>>(n, rcond_min);
    default: return std::make_unique<PivotedLu<6>>(n, rcond_min);
  }
}

}  // namespace terminus
