// Matrix algebra: sum, product (matmul or scalar gain), gain, hadamard, transpose,
// concatenation, element selection.
#include "blocks/leibniz.hpp"
#include "core/registry.hpp"

#include <cmath>

namespace terminus {
namespace {

// sum — y = s1*u1 + s2*u2 + ..., signs from the string `signs`; 1x1 inputs broadcast.
class Sum final : public Block {
 public:
  explicit Sum(const Params& p) {
    const std::string s = p.text("signs", "++");
    if (s.empty() || s.size() > 1000) throw ParameterError("signs", "parameter 'signs' must have 1 to 1000 characters of + and -");
    for (char ch : s) {
      if (ch != '+' && ch != '-') throw ParameterError("signs", "parameter 'signs' = \"" + s + "\" may hold only + and -");
      signs_.push_back(ch == '+' ? 1.0 : -1.0);
      inputs_.push_back(declare_input("u" + std::to_string(inputs_.size() + 1)));
    }
    y_ = declare_output("y", [this](const ShapeQuery& q) {
      Shape out = Shape::scalar();
      for (InputPort u : inputs_)
        if (!q[u].is_scalar()) out = Shape::dense(q[u].rows, q[u].cols);
      return out;
    });
  }

  void check_shapes(const ShapeQuery& q) const override {
    const InputPort* first = nullptr;
    for (const InputPort& u : inputs_) {
      if (q[u].sparse) throw ShapeError("sparse operands are not supported by sum yet", {u});
      if (q[u].is_scalar()) continue;
      if (first && !q[u].same_size(q[*first])) throw ShapeError("shapes do not match", {*first, u});
      if (!first) first = &u;
    }
  }

  void output(const Context& c) override { combine(c, 0); }
  void output_derivative(const Context& c, int order) override { combine(c, order); }
  int derivative_order() const override { return any_order; }

 private:
  void combine(const Context& c, int order) {
    Matrix& y = order == 0 ? c.out(y_) : c.dout(y_, order);
    y.setZero();
    for (size_t i = 0; i < inputs_.size(); ++i) {
      if (order > 0 && c.din_is_zero(inputs_[i], order)) continue;
      const Matrix& u = c.din(inputs_[i], order);
      if (u.size() == 1 && y.size() != 1)
        y.array() += signs_[i] * u(0, 0);
      else
        y.noalias() += signs_[i] * u;
    }
  }

  std::vector<double> signs_;
  std::vector<InputPort> inputs_;
  OutputPort y_;
};
TERMINUS_REGISTER_BLOCK(Sum, {.name = "sum",
                              .summary = "signed sum of its inputs; `a + b - c` in a diagram",
                              .formula = "y = s1*u1 + s2*u2 + ... (1x1 inputs broadcast)",
                              .derivative_rule = "dy = s1*du1 + s2*du2 + ..., at every order",
                              .inputs = {{"u1..un", "same shape, or 1x1"}},
                              .outputs = {{"y", "the inputs' shape"}},
                              .params = {{"signs", "\"++\"", "one + or - per input"}},
                              .family = "math"});

// mtimes — y = a*b: the matrix product, or a scalar gain when either side is 1x1.
class MatrixProduct final : public Block {
 public:
  explicit MatrixProduct(const Params&) {
    a_ = declare_input("a");
    b_ = declare_input("b");
    y_ = declare_output("y", [this](const ShapeQuery& q) {
      Shape a = q[a_], b = q[b_];
      if (a.is_scalar()) return Shape::dense(b.rows, b.cols);
      if (b.is_scalar()) return Shape::dense(a.rows, a.cols);
      if (a.cols != b.rows) throw ShapeError("inner dimensions do not agree for a matrix product", {a_, b_});
      return Shape::dense(a.rows, b.cols);
    });
  }
  void check_shapes(const ShapeQuery& q) const override {
    if (q[a_].sparse || q[b_].sparse) throw ShapeError("sparse operands are not supported by mtimes yet", {a_, b_});
  }
  void output(const Context& c) override { product(c.in(a_), c.in(b_), c.out(y_), false, 1.0); }
  // Leibniz: d^k(ab) = sum_j C(k, j) d^j a * d^(k-j) b
  void output_derivative(const Context& c, int order) override {
    Matrix& y = c.dout(y_, order);
    y.setZero();
    for (int j = 0; j <= order; ++j) {
      if ((j > 0 && c.din_is_zero(a_, j)) || (order - j > 0 && c.din_is_zero(b_, order - j))) continue;
      product(c.din(a_, j), c.din(b_, order - j), y, true, binomial(order, j));
    }
  }
  int derivative_order() const override { return any_order; }

 private:
  static void product(const Matrix& a, const Matrix& b, Matrix& y, bool accumulate, double weight) {
    if (a.size() == 1) {
      if (accumulate) y.noalias() += (weight * a(0, 0)) * b; else y.noalias() = (weight * a(0, 0)) * b;
    } else if (b.size() == 1) {
      if (accumulate) y.noalias() += (weight * b(0, 0)) * a; else y.noalias() = (weight * b(0, 0)) * a;
    } else {
      if (accumulate) y.noalias() += weight * (a * b); else y.noalias() = a * b;
    }
  }
  InputPort a_, b_;
  OutputPort y_;
};
TERMINUS_REGISTER_BLOCK(MatrixProduct, {.name = "mtimes",
                                        .summary = "matrix product, or scalar gain when a side is 1x1; `a*b`",
                                        .formula = "y = a*b",
                                        .derivative_rule = "dy = da*b + a*db (Leibniz at every order)",
                                        .inputs = {{"a", "m x n, or 1x1"}, {"b", "n x p, or 1x1"}},
                                        .outputs = {{"y", "m x p"}},
                                        .family = "math"});

// gain — y = k*u for a constant k (a scalar or a matrix).
class Gain final : public Block {
 public:
  explicit Gain(const Params& p) : k_(p.matrix("k")) {
    u_ = declare_input("u");
    y_ = declare_output("y", [this](const ShapeQuery& q) {
      Shape u = q[u_];
      if (k_.size() == 1) return Shape::dense(u.rows, u.cols);
      if (k_.cols() != u.rows) throw ShapeError("gain k is " + std::to_string(k_.rows()) + "x" + std::to_string(k_.cols()) + ", which cannot multiply", {u_});
      return Shape::dense(k_.rows(), u.cols);
    });
  }
  void output(const Context& c) override { apply(c.in(u_), c.out(y_)); }
  void output_derivative(const Context& c, int order) override { apply(c.din(u_, order), c.dout(y_, order)); }
  int derivative_order() const override { return any_order; }

 private:
  void apply(const Matrix& u, Matrix& y) const {
    if (k_.size() == 1) y.noalias() = k_(0, 0) * u; else y.noalias() = k_ * u;
  }
  Matrix k_;
  InputPort u_;
  OutputPort y_;
};
TERMINUS_REGISTER_BLOCK(Gain, {.name = "gain",
                               .summary = "constant gain",
                               .formula = "y = k*u",
                               .derivative_rule = "dy = k*du, at every order",
                               .inputs = {{"u", "any shape"}},
                               .outputs = {{"y", "shape of k*u"}},
                               .params = {{"k", "", "scalar or matrix"}},
                               .family = "math"});

// hadamard — y = a .* b, element by element.
class Hadamard final : public Block {
 public:
  explicit Hadamard(const Params&) {
    a_ = declare_input("a");
    b_ = declare_input("b");
    y_ = declare_output("y", [this](const ShapeQuery& q) {
      Shape a = q[a_], b = q[b_];
      if (a.is_scalar()) return Shape::dense(b.rows, b.cols);
      if (!b.is_scalar() && !a.same_size(b)) throw ShapeError("shapes do not match for .*", {a_, b_});
      return Shape::dense(a.rows, a.cols);
    });
  }
  void output(const Context& c) override {
    c.out(y_).setZero();
    accumulate(c.in(a_), c.in(b_), c.out(y_), 1.0);
  }
  void output_derivative(const Context& c, int order) override {
    Matrix& y = c.dout(y_, order);
    y.setZero();
    for (int j = 0; j <= order; ++j) {
      if ((j > 0 && c.din_is_zero(a_, j)) || (order - j > 0 && c.din_is_zero(b_, order - j))) continue;
      accumulate(c.din(a_, j), c.din(b_, order - j), y, binomial(order, j));
    }
  }
  int derivative_order() const override { return any_order; }

 private:
  static void accumulate(const Matrix& a, const Matrix& b, Matrix& y, double w) {
    if (a.size() == 1 && y.size() != 1) y.noalias() += (w * a(0, 0)) * b;
    else if (b.size() == 1 && y.size() != 1) y.noalias() += (w * b(0, 0)) * a;
    else y.array() += w * a.array() * b.array();
  }
  InputPort a_, b_;
  OutputPort y_;
};
TERMINUS_REGISTER_BLOCK(Hadamard, {.name = "hadamard",
                                   .summary = "element-wise product; `a .* b`",
                                   .formula = "y = a .* b",
                                   .derivative_rule = "dy = da .* b + a .* db (Leibniz at every order)",
                                   .inputs = {{"a", "any shape, or 1x1"}, {"b", "shape of a, or 1x1"}},
                                   .outputs = {{"y", "shape of a"}},
                                   .family = "math"});

// transpose — y = u'.
class Transpose final : public Block {
 public:
  explicit Transpose(const Params&) {
    u_ = declare_input("u");
    y_ = declare_output("y", [this](const ShapeQuery& q) { return Shape::dense(q[u_].cols, q[u_].rows); });
  }
  void check_shapes(const ShapeQuery& q) const override {
    if (q[u_].sparse) throw ShapeError("sparse operands are not supported by transpose yet", {u_});
  }
  void output(const Context& c) override { c.out(y_).noalias() = c.in(u_).transpose(); }
  void output_derivative(const Context& c, int order) override { c.dout(y_, order).noalias() = c.din(u_, order).transpose(); }
  int derivative_order() const override { return any_order; }

 private:
  InputPort u_;
  OutputPort y_;
};
TERMINUS_REGISTER_BLOCK(Transpose, {.name = "transpose",
                                    .summary = "matrix transpose; `u'`",
                                    .formula = "y = u'",
                                    .derivative_rule = "dy = du'",
                                    .inputs = {{"u", "m x n"}},
                                    .outputs = {{"y", "n x m"}},
                                    .family = "math"});

// concat — block matrix [u1, u2; u3, u4]: `layout` gives how many blocks each block row holds.
class Concat final : public Block {
 public:
  explicit Concat(const Params& p) {
    Matrix layout = p.matrix("layout");
    if (layout.size() == 0 || (layout.rows() != 1 && layout.cols() != 1))
      throw ParameterError("layout", "parameter 'layout' must be a vector of block counts per row");
    for (Index i = 0; i < layout.size(); ++i) {
      double n = layout(i);
      if (n < 1 || n != std::floor(n) || n > 10000) throw ParameterError("layout", "parameter 'layout' entries must be whole numbers >= 1");
      std::vector<InputPort> row;
      for (int j = 0; j < static_cast<int>(n); ++j) row.push_back(declare_input("u" + std::to_string(input_count() + 1)));
      rows_.push_back(row);
    }
    y_ = declare_output("y", [this](const ShapeQuery& q) {
      Index total_rows = 0, width = -1;
      for (const auto& row : rows_) {
        Index height = q[row[0]].rows, row_width = 0;
        for (InputPort u : row) {
          if (q[u].rows != height) throw ShapeError("blocks in one row of [ ] must have the same number of rows", {row[0], u});
          row_width += q[u].cols;
        }
        if (width >= 0 && row_width != width) throw ShapeError("rows of [ ] must have the same number of columns", {rows_[0][0], row[0]});
        width = row_width;
        total_rows += height;
      }
      return Shape::dense(total_rows, width);
    });
  }
  void check_shapes(const ShapeQuery& q) const override {
    for (const auto& row : rows_)
      for (InputPort u : row)
        if (q[u].sparse) throw ShapeError("sparse blocks in [ ] are not supported yet", {u});
  }
  void output(const Context& c) override { place(c, 0); }
  void output_derivative(const Context& c, int order) override { place(c, order); }
  int derivative_order() const override { return any_order; }

 private:
  void place(const Context& c, int order) {
    Matrix& y = order == 0 ? c.out(y_) : c.dout(y_, order);
    Index r = 0;
    for (const auto& row : rows_) {
      Index col = 0, height = c.input_shape(row[0]).rows;
      for (InputPort u : row) {
        const Shape& s = c.input_shape(u);
        if (order > 0 && c.din_is_zero(u, order))
          y.block(r, col, s.rows, s.cols).setZero();
        else
          y.block(r, col, s.rows, s.cols) = c.din(u, order);
        col += s.cols;
      }
      r += height;
    }
  }
  std::vector<std::vector<InputPort>> rows_;
  OutputPort y_;
};
TERMINUS_REGISTER_BLOCK(Concat, {.name = "concat",
                                 .summary = "block matrix from its inputs, row by row; `[a, b; c, d]`",
                                 .formula = "y = [u1, u2, ...; ...]",
                                 .derivative_rule = "dy = [du1, du2, ...; ...], at every order",
                                 .inputs = {{"u1..un", "blocks, in row-major order"}},
                                 .outputs = {{"y", "the assembled matrix"}},
                                 .params = {{"layout", "", "number of blocks in each block row, e.g. [2, 2]"}},
                                 .family = "math"});

}  // namespace
}  // namespace terminus
