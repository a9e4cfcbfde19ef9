// Linear algebra: solve(M, B) = M \ B, and norms.
#include "blocks/leibniz.hpp"
#include "linear/dense_lu_code.hpp"
#include "linear/linear_solvers.hpp"
#include "core/error.hpp"
#include "core/registry.hpp"

#include <cmath>
#include <cstdio>

namespace terminus {
namespace {

// mrdivide — X = B / M, the solution of X M = B (B / m for a 1x1 m), by LU of M'.
class RightSolve final : public Block {
 public:
  explicit RightSolve(const Params& p) : rcond_min_(p.scalar("rcond_min", 1e-14, Range::closed(0.0, 1.0))) {
    b_ = declare_input("B");
    m_ = declare_input("M");
    x_ = declare_output("X", [this](const ShapeQuery& q) {
      Shape b = q[b_], m = q[m_];
      if (m.is_scalar()) return Shape::dense(b.rows, b.cols);
      if (!m.is_square()) throw ShapeError("the matrix of B / M must be square", {m_});
      if (b.cols != m.rows) throw ShapeError("B / M needs as many columns in B as rows in M", {b_, m_});
      return Shape::dense(b.rows, b.cols);
    });
  }
  void prepare(const Context& c) override {
    const Index n = c.input_shape(m_).rows, p = c.input_shape(b_).rows;
    lu_ = make_dense_lu(n, rcond_min_);
    rhs_.resize(p, n);
    mt_.resize(n, n);
    rhs_t_.resize(n, p);
    x_t_.resize(n, p);
  }
  void output(const Context& c) override {
    const auto m = c.in(m_);
    if (m.size() == 1) {
      if (m(0, 0) == 0.0 || !std::isfinite(m(0, 0))) throw BlockFault("division by zero");
      c.out(x_).noalias() = c.in(b_) / m(0, 0);
      return;
    }
    mt_ = m.transpose();
    lu_->factor(mt_, [&c] { c.check_interrupt(); });
    solve_transposed(c.in(b_), c.out(x_));
  }
  // X M = B: d^k X = (d^k B - sum_{j>=1} C(k, j) d^(k-j) X d^j M) / M
  void output_derivative(const Context& c, int order) override {
    if (c.din_is_zero(b_, order)) rhs_.setZero(); else rhs_ = c.din(b_, order);
    for (int j = 1; j <= order; ++j) {
      if (c.din_is_zero(m_, j)) continue;
      const auto xj = order - j == 0 ? c.out(x_) : c.dout(x_, order - j);
      const auto mj = c.din(m_, j);
      if (mj.size() == 1) rhs_.noalias() -= (binomial(order, j) * mj(0, 0)) * xj;
      else rhs_.noalias() -= binomial(order, j) * (xj * mj);
    }
    const auto m = c.in(m_);
    if (m.size() == 1) c.dout(x_, order).noalias() = rhs_ / m(0, 0);
    else solve_transposed(rhs_, c.dout(x_, order));
  }
  int derivative_order() const override { return any_order; }
  // As above: the LU of M' (linear/dense_lu_code.hpp) and solve_transposed()'s copies.
  bool emit(Emitter& g, const Emission& what) const override {
    const Index n = g.input_shape(m_).rows, p = g.input_shape(b_).rows;
    const bool scalar = g.input_shape(m_).size() == 1;
    const std::string m = g.in(m_), x = g.out(x_, what.order), size = std::to_string(p * n);
    std::optional<DenseLuCode> lu;
    if (!scalar && !(lu = DenseLuCode::make(g, n, rcond_min_))) return false;
    auto transpose = [](Index rows, Index cols) {  // from[k] of y = u' for u rows x cols
      std::vector<Index> from;
      for (Index i = 0; i < rows; ++i)
        for (Index j = 0; j < cols; ++j) from.push_back(i + j * rows);
      return from;
    };
    // x = b / M, as x' = M' \ b'
    auto solve_transposed = [&](const std::string& b) {
      const std::string bt = g.member("std::array<double, " + size + ">", "rhs_t") + ".data()";
      const std::string xt = g.member("std::array<double, " + size + ">", "x_t") + ".data()";
      g.line(gather_code(bt, b, transpose(p, n)));
      lu->solve(g, bt, xt, p);
      g.line(gather_code(x, xt, transpose(n, p)));
    };
    if (what.order == 0) {
      if (scalar) {
        g.fault_if(m + "[0] == 0.0 || !std::isfinite(" + m + "[0])", "division by zero");
        g.line("for (int k = 0; k < " + size + "; ++k) " + x + "[k] = " + g.in(b_) + "[k] / " + m + "[0];");
        return true;
      }
      const std::string mt = g.member("std::array<double, " + std::to_string(n * n) + ">", "mt") + ".data()";
      g.line(gather_code(mt, m, transpose(n, n)));
      lu->factor(g, mt);
      solve_transposed(g.in(b_));
      return true;
    }
    const int order = what.order;
    const std::string rhs = g.member("Eigen::MatrixXd", "rhs", "(" + std::to_string(p) + ", " + std::to_string(n) + ")");
    g.line(g.din_is_zero(b_, order) ? rhs + ".setZero();" : rhs + " = " + matrix_view(g.in(b_, order), p, n) + ";");
    for (int j = 1; j <= order; ++j) {
      if (g.din_is_zero(m_, j)) continue;
      const std::string xj = matrix_view(order - j == 0 ? g.out(x_) : g.out(x_, order - j), p, n);
      if (scalar) g.line(rhs + ".noalias() -= (" + literal(binomial(order, j)) + " * " + g.in(m_, j) + "[0]) * " + xj + ";");
      else g.line(rhs + ".noalias() -= " + literal(binomial(order, j)) + " * (" + xj + " * " + matrix_view(g.in(m_, j), n, n) + ");");
    }
    if (scalar) g.line("for (int k = 0; k < " + size + "; ++k) " + x + "[k] = " + rhs + "(k) / " + m + "[0];");
    else solve_transposed(rhs + ".data()");
    return true;
  }

 private:
  // x = b / M, as x' = M' \ b'
  void solve_transposed(ConstView b, View x) {
    rhs_t_ = b.transpose();
    lu_->solve(rhs_t_, x_t_);
    x = x_t_.transpose();
  }

  double rcond_min_;
  std::unique_ptr<DenseLu> lu_;  // of M'
  Matrix rhs_, mt_, rhs_t_, x_t_;
  InputPort b_, m_;
  OutputPort x_;
};
TERMINUS_REGISTER_BLOCK(RightSolve, {.name = "mrdivide",
                                     .summary = "right division; `B / M`",
                                     .formula = "X = B / M, so that X*M = B (B divided by m for a 1x1 m)",
                                     .derivative_rule = "dX = (dB - X*dM) / M",
                                     .inputs = {{"B", "p x n"}, {"M", "n x n, or 1x1"}},
                                     .outputs = {{"X", "p x n"}},
                                     .params = {{"rcond_min", "1e-14", "smallest reciprocal condition estimate accepted"}},
                                     .family = "linalg"});

// norm — the Frobenius (default), infinity, or vector 2-norm of a signal.
class Norm final : public Block {
 public:
  explicit Norm(const Params& p) : kind_(p.choice("type", "fro", {"fro", "2", "inf"})) {
    u_ = declare_input("u");
    y_ = declare_output("y", shape_rules::fixed(Shape::scalar()));
  }
  void check_shapes(const ShapeQuery& q) const override {
    if (kind_ == "2" && q[u_].rows != 1 && q[u_].cols != 1 && q[u_].sparse)
      throw ShapeError("the 2-norm of a sparse matrix is not available; use type = \"fro\"", {u_});
    if (kind_ == "inf" && q[u_].sparse) throw ShapeError("the infinity norm of a sparse matrix is not available", {u_});
  }
  void prepare(const Context& c) override {
    const Shape& s = c.input_shape(u_);
    matrix_two_norm_ = kind_ == "2" && s.rows > 1 && s.cols > 1;  // an empty or vector input: the 2-norm is the Frobenius norm
    if (matrix_two_norm_) svd_ = Eigen::JacobiSVD<Matrix>(s.rows, s.cols, Eigen::ComputeThinU | Eigen::ComputeThinV);
  }
  void output(const Context& c) override {
    if (c.input_shape(u_).sparse) {
      const SparseMatrix& u = c.in_sparse(u_);
      c.out(y_)(0, 0) = Eigen::Map<const Vector>(u.valuePtr(), u.nonZeros()).norm();
      return;
    }
    const auto u = c.in(u_);
    if (matrix_two_norm_) {
      svd_.compute(u, Eigen::ComputeThinU | Eigen::ComputeThinV);
      c.out(y_)(0, 0) = svd_.singularValues()(0);
      return;
    }
    c.out(y_)(0, 0) = kind_ == "inf" ? (u.size() ? u.cwiseAbs().rowwise().sum().maxCoeff() : 0.0) : u.norm();
  }
  // Frobenius: d|U| = <U, dU> / |U| (0 at U = 0, where the norm has no derivative);
  // matrix 2-norm: d sigma_1 = u1' dU v1 for a simple largest singular value
  void output_derivative(const Context& c, int) override {
    if (c.input_shape(u_).sparse) {
      const SparseMatrix& u = c.in_sparse(u_);
      auto values = Eigen::Map<const Vector>(u.valuePtr(), u.nonZeros());
      auto dvalues = Eigen::Map<const Vector>(c.din_sparse(u_, 1).valuePtr(), u.nonZeros());
      const double n = values.norm();
      c.dout(y_, 1)(0, 0) = n > 0 ? values.dot(dvalues) / n : 0.0;
      return;
    }
    const auto u = c.in(u_);
    const auto du = c.din(u_, 1);
    double d = 0;
    if (matrix_two_norm_) {
      d = svd_.matrixU().col(0).dot(du * svd_.matrixV().col(0));
    } else if (kind_ == "inf") {
      if (u.size()) {
        Index row;
        u.cwiseAbs().rowwise().sum().maxCoeff(&row);
        for (Index j = 0; j < u.cols(); ++j) d += (u(row, j) > 0 ? 1 : u(row, j) < 0 ? -1 : 0) * du(row, j);
      }
    } else {
      const double n = u.norm();
      d = n > 0 ? u.cwiseProduct(du).sum() / n : 0.0;
    }
    c.dout(y_, 1)(0, 0) = d;
  }
  int derivative_order() const override { return 1; }

 private:
  std::string kind_;
  bool matrix_two_norm_ = false;
  Eigen::JacobiSVD<Matrix> svd_;
  InputPort u_;
  OutputPort y_;
};
TERMINUS_REGISTER_BLOCK(Norm, {.name = "norm",
                               .summary = "matrix or vector norm",
                               .formula = "y = |u| (Frobenius by default; \"inf\": largest row sum; \"2\": largest singular value)",
                               .derivative_rule = "dy = <u, du>/|u| (Frobenius); u1'*du*v1 (2); sign(u_i*)·du_i* on the largest row (inf)",
                               .inputs = {{"u", "any dense shape"}},
                               .outputs = {{"y", "1x1"}},
                               .params = {{"type", "\"fro\"", "\"fro\", \"2\" or \"inf\""}},
                               .family = "linalg"});

// inv — X = U^-1 for a small dense square U (prefer solve(M, B) in networks).
class Inverse final : public Block {
 public:
  explicit Inverse(const Params& p) : rcond_min_(p.scalar("rcond_min", 1e-14, Range::closed(0.0, 1.0))) {
    u_ = declare_input("U");
    x_ = declare_output("X", [this](const ShapeQuery& q) {
      if (!q[u_].is_square()) throw ShapeError("inv needs a square matrix", {u_});
      return Shape::dense(q[u_].rows, q[u_].cols);
    });
  }
  void check_shapes(const ShapeQuery& q) const override {
    if (q[u_].sparse) throw ShapeError("inv of a sparse matrix is not supported; use solve(M, B)", {u_});
  }
  void prepare(const Context& c) override {
    const Index n = c.input_shape(u_).rows;
    lu_ = make_dense_lu(n, rcond_min_);
    work_.resize(n, n);
  }
  void output(const Context& c) override {
    lu_->factor(c.in(u_), [&c] { c.check_interrupt(); });
    lu_->inverse(c.out(x_));
  }
  // X U = I: d^k X = -(sum_{j=1..k} C(k, j) d^(k-j) X d^j U) X
  void output_derivative(const Context& c, int order) override {
    work_.setZero();
    for (int j = 1; j <= order; ++j) {
      if (c.din_is_zero(u_, j)) continue;
      const auto xj = order - j == 0 ? c.out(x_) : c.dout(x_, order - j);
      work_.noalias() += binomial(order, j) * (xj * c.din(u_, j));
    }
    c.dout(x_, order).noalias() = -work_ * c.out(x_);
  }
  int derivative_order() const override { return any_order; }

 private:
  double rcond_min_;
  std::unique_ptr<DenseLu> lu_;
  Matrix work_;
  InputPort u_;
  OutputPort x_;
};
TERMINUS_REGISTER_BLOCK(Inverse, {.name = "inv",
                                  .summary = "inverse of a small dense matrix",
                                  .formula = "X = U^-1 (LU with partial pivoting)",
                                  .derivative_rule = "dX = -X dU X",
                                  .inputs = {{"U", "n x n dense"}},
                                  .outputs = {{"X", "n x n"}},
                                  .params = {{"rcond_min", "1e-14", "smallest reciprocal condition estimate accepted"}},
                                  .family = "linalg"});

// trace — y = sum of the diagonal.
class Trace final : public Block {
 public:
  explicit Trace(const Params&) {
    u_ = declare_input("U");
    y_ = declare_output("y", [this](const ShapeQuery& q) {
      if (!q[u_].is_square()) throw ShapeError("trace needs a square matrix", {u_});
      return Shape::scalar();
    });
  }
  void output(const Context& c) override { c.out(y_)(0, 0) = trace(c, 0); }
  void output_derivative(const Context& c, int order) override { c.dout(y_, order)(0, 0) = trace(c, order); }
  int derivative_order() const override { return any_order; }

 private:
  double trace(const Context& c, int order) const {
    return c.input_shape(u_).sparse ? Matrix(c.din_sparse(u_, order).diagonal()).sum() : c.din(u_, order).trace();
  }
  InputPort u_;
  OutputPort y_;
};
TERMINUS_REGISTER_BLOCK(Trace, {.name = "trace",
                                .summary = "trace of a square matrix",
                                .formula = "y = sum_i U(i, i)",
                                .derivative_rule = "dy = trace(dU), at every order",
                                .inputs = {{"U", "n x n, dense or sparse"}},
                                .outputs = {{"y", "1x1"}},
                                .family = "linalg"});

// kron — the Kronecker product of two dense matrices.
class Kronecker final : public Block {
 public:
  explicit Kronecker(const Params&) {
    a_ = declare_input("a");
    b_ = declare_input("b");
    y_ = declare_output("y", [this](const ShapeQuery& q) { return Shape::dense(q[a_].rows * q[b_].rows, q[a_].cols * q[b_].cols); });
  }
  void check_shapes(const ShapeQuery& q) const override {
    if (q[a_].sparse || q[b_].sparse) throw ShapeError("kron of sparse matrices is not supported", {a_, b_});
  }
  void output(const Context& c) override {
    c.out(y_).setZero();
    accumulate(c.in(a_), c.in(b_), 1.0, c.out(y_));
  }
  // Leibniz: d^k kron(a, b) = sum_j C(k, j) kron(d^j a, d^(k-j) b)
  void output_derivative(const Context& c, int order) override {
    auto y = c.dout(y_, order);
    y.setZero();
    for (int j = 0; j <= order; ++j) {
      if ((j > 0 && c.din_is_zero(a_, j)) || (order - j > 0 && c.din_is_zero(b_, order - j))) continue;
      accumulate(c.din(a_, j), c.din(b_, order - j), binomial(order, j), y);
    }
  }
  int derivative_order() const override { return any_order; }

 private:
  static void accumulate(ConstView a, ConstView b, double w, View y) {
    for (Index j = 0; j < a.cols(); ++j)
      for (Index i = 0; i < a.rows(); ++i) y.block(i * b.rows(), j * b.cols(), b.rows(), b.cols()) += (w * a(i, j)) * b;
  }
  InputPort a_, b_;
  OutputPort y_;
};
TERMINUS_REGISTER_BLOCK(Kronecker, {.name = "kron",
                                    .summary = "Kronecker product",
                                    .formula = "y = kron(a, b): the blocks a(i, j) * b",
                                    .derivative_rule = "dy = kron(da, b) + kron(a, db) (Leibniz at every order)",
                                    .inputs = {{"a", "m x n dense"}, {"b", "p x q dense"}},
                                    .outputs = {{"y", "mp x nq"}},
                                    .family = "linalg"});

}  // namespace
}  // namespace terminus
