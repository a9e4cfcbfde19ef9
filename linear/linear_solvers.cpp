#include "linear/linear_solvers.hpp"

#include "core/error.hpp"
#include "core/operating_point.hpp"
#include "linear/factorisation_choice.hpp"
#include "linear/sparse_lu.hpp"

#include <cholmod.h>
#include <klu.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace terminus {

void LinearSolver::operating_point(StateArchive& a, const Signal&) { a("rcond", rcond_); }

namespace {

// Dense M: LU with partial pivoting (dense_lu.hpp). A sparse M given to it is copied into a
// dense buffer.
class DenseLuSolver final : public LinearSolver {
 public:
  explicit DenseLuSolver(double rcond_min) : rcond_min_(rcond_min) {}
  void analyse(const Signal& m) override {
    lu_ = make_dense_lu(m.shape.rows, rcond_min_);
    if (m.shape.sparse) dense_.resize(m.shape.rows, m.shape.cols);
  }
  void factor(const Signal& m, const std::function<void()>& pause) override {
    if (m.shape.sparse) {
      dense_ = m.sparse;
      lu_->factor(dense_, pause);
    } else {
      lu_->factor(m.value(), pause);
    }
    rcond_ = lu_->rcond();
    ++factorisations_;
  }
  void solve(ConstView rhs, View x) override { lu_->solve(rhs, x); }
  int determinant_sign() const override { return lu_ ? lu_->determinant_sign() : 0; }
  std::vector<BlockStatistic> statistics() const override { return {{"factorisations", static_cast<double>(factorisations_)}}; }

 private:
  double rcond_min_;
  std::unique_ptr<DenseLu> lu_;
  Matrix dense_;
  long factorisations_ = 0;
};

// Sparse M: KLU. The ordering (klu_analyze) is computed once; each evaluation
// refactors with the previous pivot order (klu_refactor) and falls back to a full
// factorisation with fresh pivoting when the pivots have degraded.
class Klu final : public LinearSolver {
 public:
  explicit Klu(double rcond_min) : rcond_min_(rcond_min) { klu_defaults(&common_); }
  ~Klu() override {
    if (numeric_) klu_free_numeric(&numeric_, &common_);
    if (symbolic_) klu_free_symbolic(&symbolic_, &common_);
  }
  void analyse(const Signal& m) override {
    const SparseMatrix& a = m.sparse;
    n_ = static_cast<int>(a.rows());
    symbolic_ = klu_analyze(n_, const_cast<int*>(a.outerIndexPtr()), const_cast<int*>(a.innerIndexPtr()), &common_);
    if (!symbolic_) throw BlockFault("KLU could not analyse the matrix (status " + std::to_string(common_.status) + ")");
    ++analyses_;
  }
  void factor(const Signal& m, const std::function<void()>&) override {
    const SparseMatrix& a = m.sparse;
    int* p = const_cast<int*>(a.outerIndexPtr());
    int* i = const_cast<int*>(a.innerIndexPtr());
    double* x = const_cast<double*>(a.valuePtr());
    bool fresh = false;
    if (numeric_) {
      if (!klu_refactor(p, i, x, symbolic_, numeric_, &common_)) {
        klu_free_numeric(&numeric_, &common_);
      } else {
        ++refactorisations_;
      }
    }
    if (!numeric_) {
      numeric_ = klu_factor(p, i, x, symbolic_, &common_);
      ++factorisations_;
      fresh = true;
      pivoted_.assign(x, x + a.nonZeros());
      if (!numeric_) throw BlockFault(singular_message(0.0));
    }
    klu_rcond(symbolic_, numeric_, &common_);
    if (!(common_.rcond >= rcond_min_) && !fresh) {
      // The old pivot order has become poor for these values: pivot afresh.
      klu_free_numeric(&numeric_, &common_);
      numeric_ = klu_factor(p, i, x, symbolic_, &common_);
      ++factorisations_;
      fresh = true;
      pivoted_.assign(x, x + a.nonZeros());
      if (!numeric_) throw BlockFault(singular_message(0.0));
      klu_rcond(symbolic_, numeric_, &common_);
    }
    last_fresh_ = fresh;
    rcond_ = common_.rcond;
    if (!(common_.rcond >= rcond_min_)) throw BlockFault(singular_message(common_.rcond));
  }
  void solve(ConstView rhs, View x) override {
    x = rhs;
    klu_solve(symbolic_, numeric_, n_, static_cast<int>(x.cols()), x.data(), &common_);
  }
  // The factorisation the saved run held: pivoted afresh at the values it last pivoted at, and
  // refactored at M's values (the ones restored) where its last factorisation was a refactorisation.
  void operating_point(StateArchive& a, const Signal& m) override {
    LinearSolver::operating_point(a, m);
    a("klu_analyses", analyses_);
    a("klu_factorisations", factorisations_);
    a("klu_refactorisations", refactorisations_);
    a("klu_pivoted", pivoted_);
    a("klu_last_fresh", last_fresh_);
    if (!a.restoring() || pivoted_.empty()) return;
    const SparseMatrix& s = m.sparse;
    if (static_cast<Index>(pivoted_.size()) != s.nonZeros()) throw OperatingPointError("the state file's KLU factorisation is of another pattern");
    int* p = const_cast<int*>(s.outerIndexPtr());
    int* i = const_cast<int*>(s.innerIndexPtr());
    if (numeric_) klu_free_numeric(&numeric_, &common_);
    numeric_ = klu_factor(p, i, pivoted_.data(), symbolic_, &common_);
    if (numeric_ && !last_fresh_) klu_refactor(p, i, const_cast<double*>(s.valuePtr()), symbolic_, numeric_, &common_);
  }
  std::vector<BlockStatistic> statistics() const override {
    const double factor_nonzeros = numeric_ ? static_cast<double>(numeric_->lnz) + numeric_->unz : 0.0;
    return {{"symbolic_analyses", static_cast<double>(analyses_)},
            {"factorisations", static_cast<double>(factorisations_)},
            {"refactorisations", static_cast<double>(refactorisations_)},
            {"factor_nonzeros", factor_nonzeros}};
  }

 private:
  double rcond_min_;
  klu_common common_;
  klu_symbolic* symbolic_ = nullptr;
  klu_numeric* numeric_ = nullptr;
  int n_ = 0;
  long analyses_ = 0, factorisations_ = 0, refactorisations_ = 0;
  std::vector<double> pivoted_;  // M's values at the last fresh factorisation, whose pivots refactor reuses
  bool last_fresh_ = false;
};

// Sparse symmetric positive definite M: CHOLMOD, reading the upper triangle.
// The analysis (ordering, supernodes) is done once; cholmod_factorize each evaluation;
// solves reuse their workspace (cholmod_solve2), so nothing is allocated per step.
class Cholmod final : public LinearSolver {
 public:
  explicit Cholmod(double rcond_min) : rcond_min_(rcond_min) {
    cholmod_start(&common_);
    common_.print = 0;
    common_.error_handler = nullptr;
  }
  ~Cholmod() override {
    if (factor_) cholmod_free_factor(&factor_, &common_);
    if (x_) cholmod_free_dense(&x_, &common_);
    if (y_) cholmod_free_dense(&y_, &common_);
    if (e_) cholmod_free_dense(&e_, &common_);
    cholmod_finish(&common_);
  }
  void analyse(const Signal& m) override {
    wrap(m.sparse);
    factor_ = cholmod_analyze(&a_, &common_);
    if (!factor_) throw BlockFault("CHOLMOD could not analyse the matrix (status " + std::to_string(common_.status) + ")");
    ++analyses_;
  }
  void factor(const Signal& m, const std::function<void()>&) override {
    wrap(m.sparse);
    cholmod_factorize(&a_, factor_, &common_);
    ++factorisations_;
    if (common_.status == CHOLMOD_NOT_POSDEF || factor_->minor < factor_->n)
      throw NotPositiveDefinite("matrix is not positive definite (the factorisation failed at column " + std::to_string(factor_->minor + 1) +
                                "); use method = \"klu\" for a matrix that is not SPD");
    if (common_.status < CHOLMOD_OK) throw BlockFault("CHOLMOD failed (status " + std::to_string(common_.status) + ")");
    const double rcond = cholmod_rcond(factor_, &common_);
    rcond_ = rcond;
    if (!(rcond >= rcond_min_)) throw BlockFault(singular_message(rcond));
  }
  void solve(ConstView rhs, View x) override {
    cholmod_dense b{};
    b.nrow = static_cast<size_t>(rhs.rows());
    b.ncol = static_cast<size_t>(rhs.cols());
    b.nzmax = b.nrow * b.ncol;
    b.d = b.nrow;
    b.x = const_cast<double*>(rhs.data());
    b.xtype = CHOLMOD_REAL;
    b.dtype = CHOLMOD_DOUBLE;
    if (!cholmod_solve2(CHOLMOD_A, factor_, &b, nullptr, &x_, nullptr, &y_, &e_, &common_))
      throw BlockFault("CHOLMOD solve failed (status " + std::to_string(common_.status) + ")");
    x = Eigen::Map<const Matrix>(static_cast<const double*>(x_->x), rhs.rows(), rhs.cols());
  }
  std::vector<BlockStatistic> statistics() const override {
    // entries of L's storage: xsize for a supernodal factor, nzmax for a simplicial one
    const double factor_nonzeros = factor_ ? static_cast<double>(factor_->is_super ? factor_->xsize : factor_->nzmax) : 0.0;
    return {{"symbolic_analyses", static_cast<double>(analyses_)},
            {"factorisations", static_cast<double>(factorisations_)},
            {"factor_nonzeros", factor_nonzeros}};
  }

 private:
  void wrap(const SparseMatrix& m) {
    a_ = cholmod_sparse{};
    a_.nrow = static_cast<size_t>(m.rows());
    a_.ncol = static_cast<size_t>(m.cols());
    a_.nzmax = static_cast<size_t>(m.nonZeros());
    a_.p = const_cast<int*>(m.outerIndexPtr());
    a_.i = const_cast<int*>(m.innerIndexPtr());
    a_.x = const_cast<double*>(m.valuePtr());
    a_.stype = 1;  // symmetric: use the upper triangle
    a_.itype = CHOLMOD_INT;
    a_.xtype = CHOLMOD_REAL;
    a_.dtype = CHOLMOD_DOUBLE;
    a_.sorted = 1;
    a_.packed = 1;
  }
  double rcond_min_;
  cholmod_common common_;
  cholmod_sparse a_{};
  cholmod_factor* factor_ = nullptr;
  cholmod_dense *x_ = nullptr, *y_ = nullptr, *e_ = nullptr;
  long analyses_ = 0, factorisations_ = 0;
};

// Sparse M, large, with much fill (2-D and 3-D grids): UMFPACK's multifrontal LU, which factors
// dense frontal matrices with BLAS-3 (Davis, ACM TOMS 30(2), 2004); KLU's left-looking LU is the
// better one for circuit-like matrices with little fill. The symbolic analysis (the column
// ordering, COLAMD or AMD) is done once; each evaluation factors anew (UMFPACK has no refactor
// that keeps its memory), and solves reuse their workspace (umfpack_di_wsolve).
class Umfpack final : public LinearSolver {
 public:
  explicit Umfpack(double rcond_min) : rcond_min_(rcond_min) {}
  void analyse(const Signal& m) override {
    try {
      lu_.analyse(m.sparse, SparseLu<double>::Method::umfpack);
    } catch (const std::runtime_error& e) {
      throw BlockFault(e.what());
    }
    column_.resize(m.sparse.rows());
    ++analyses_;
  }
  void factor(const Signal& m, const std::function<void()>&) override {
    bool regular = false;
    try {
      regular = lu_.factor(m.sparse.valuePtr());
    } catch (const std::runtime_error& e) {  // out of memory
      throw BlockFault(e.what());
    }
    ++factorisations_;
    if (!regular) throw BlockFault(singular_message(0.0));
    rcond_ = lu_.rcond();
    if (!(rcond_ >= rcond_min_)) throw BlockFault(singular_message(rcond_));
  }
  void solve(ConstView rhs, View x) override {
    x.resize(rhs.rows(), rhs.cols());
    for (Index j = 0; j < rhs.cols(); ++j) {
      column_ = rhs.col(j);
      lu_.solve_in_place(column_);
      x.col(j) = column_;
    }
  }
  std::vector<BlockStatistic> statistics() const override {
    return {{"symbolic_analyses", static_cast<double>(analyses_)},
            {"factorisations", static_cast<double>(factorisations_)},
            {"factor_nonzeros", lu_.factor_nonzeros()}};
  }

 private:
  double rcond_min_;
  SparseLu<double> lu_;  // UMFPACK's multifrontal LU, as the Newton matrices of a large grid have it
  Vector column_;
  long analyses_ = 0, factorisations_ = 0;
};

}  // namespace

std::unique_ptr<LinearSolver> make_umfpack_solver(double rcond_min) { return std::make_unique<Umfpack>(rcond_min); }
std::unique_ptr<LinearSolver> make_dense_lu_solver(double rcond_min) { return std::make_unique<DenseLuSolver>(rcond_min); }
std::unique_ptr<LinearSolver> make_klu_solver(double rcond_min) { return std::make_unique<Klu>(rcond_min); }
std::unique_ptr<LinearSolver> make_cholmod_solver(double rcond_min) { return std::make_unique<Cholmod>(rcond_min); }

std::unique_ptr<LinearSolver> make_linear_solver(const std::string& method, bool sparse, double rcond_min) {
  if (method == "lu" || (method == "auto" && !sparse)) return make_dense_lu_solver(rcond_min);
  if (method == "auto") return make_automatic_solver(rcond_min);
  if (method == "klu") return make_klu_solver(rcond_min);
  if (method == "umfpack") return make_umfpack_solver(rcond_min);
  if (method == "cholmod") return make_cholmod_solver(rcond_min);
  throw std::invalid_argument("no factorisation is called \"" + method + "\"");
}

}  // namespace terminus
