// Matrix algebra: sum, product (matmul or scalar gain), gain, hadamard, transpose,
// concatenation, element selection.
#include "kernels/small_product.hpp"
#include "blocks/leibniz.hpp"
#include "blocks/sparse_patterns.hpp"
#include "core/codegen/emitter.hpp"
#include "core/registry.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

namespace terminus {
namespace {

// sum — y = s1*w1*u1 + s2*w2*u2 + ..., signs from the string `signs`, weights (default 1)
// from `weights`; 1x1 inputs broadcast.
// All-sparse inputs give a sparse sum on the union of their patterns.
class Sum final : public Block {
 public:
  explicit Sum(const Params& p) {
    const std::string s = p.text("signs", "++");
    if (s.empty() || s.size() > 100000) throw ParameterError("signs", "parameter 'signs' must have 1 to 100000 characters of + and -");
    for (char ch : s) {
      if (ch != '+' && ch != '-') throw ParameterError("signs", "parameter 'signs' = \"" + s + "\" may hold only + and -");
      signs_.push_back(ch == '+' ? 1.0 : -1.0);
      inputs_.push_back(declare_input("u" + std::to_string(inputs_.size() + 1)));
    }
    if (p.has("weights")) {  // a - k*b is one sum with weights [1, k] (the language folds the gain in)
      const Matrix w = p.matrix("weights");
      if (w.size() != static_cast<Index>(signs_.size()) || !w.allFinite())
        throw ParameterError("weights", "parameter 'weights' must hold one finite number per input (" + std::to_string(signs_.size()) + ")");
      for (size_t i = 0; i < signs_.size(); ++i) signs_[i] *= w(static_cast<Index>(i));
    }
    y_ = declare_output("y", [this](const ShapeQuery& q) {
      Shape out = Shape::scalar();
      bool all_sparse = true;
      for (InputPort u : inputs_) {
        // In a loop (x = A*x + b) whose other inputs are not known yet, a dense input that is
        // not 1x1 gives the sum's shape (check_shapes then checks the others against it).
        if (q.stalled() && !q.known(u)) continue;
        if (!q[u].is_scalar()) out = Shape::dense(q[u].rows, q[u].cols);
        all_sparse = all_sparse && q[u].sparse;
      }
      if (q.stalled() && out.is_scalar())
        for (InputPort u : inputs_) (void)q[u];  // nothing known gives the shape: wait for the others
      out.sparse = all_sparse && !q.stalled();
      return out;
    });
  }

  void check_shapes(const ShapeQuery& q) const override {
    const InputPort* first = nullptr;
    for (const InputPort& u : inputs_) {
      if (q[u].is_scalar() && !q[u].sparse) continue;
      if (first && !q[u].same_size(q[*first])) throw ShapeError("shapes do not match", {*first, u});
      if (!first) first = &u;
    }
  }
  // Element i of the result from element i of each argument (Jacobian sparsity).
  Dependence dependence(const Context&, PortRef, PortRef) const override { return Dependence::elementwise; }

  void prepare(const Context& c) override {
    if (!c.output_shape(y_).sparse) {
      broadcast_.clear();
      for (InputPort u : inputs_) {
        const Shape& s = c.input_shape(u);
        if (s.sparse) has_sparse_input_ = true;
        broadcast_.push_back(s.size() == 1 && c.output_shape(y_).size() != 1);
        any_broadcast_ = any_broadcast_ || broadcast_.back();
      }
      terms_.resize(inputs_.size());
      return;
    }
    SparseMatrix pattern = pattern_of(c.in_sparse(inputs_[0]));
    for (size_t i = 1; i < inputs_.size(); ++i) pattern = pattern + pattern_of(c.in_sparse(inputs_[i]));
    pattern.makeCompressed();
    for (InputPort u : inputs_) maps_.push_back(position_map(c.in_sparse(u), pattern));
    set_sparse_pattern(c, y_, pattern);
  }

  void output(const Context& c) override { combine(c, 0); }
  void output_derivative(const Context& c, int order) override { combine(c, order); }
  int derivative_order() const override { return any_order; }
  // combine_dense(), its terms written out: y[k] = s1*u1[k] + s2*u2[k] + ... left to right.
  bool emit(Emitter& g, const Emission& what) const override {
    if (g.output_shape(y_).sparse || has_sparse_input_) return false;
    const int order = what.order;
    const Index n = g.output_shape(y_).size();
    std::vector<std::string> terms;
    for (size_t i = 0; i < inputs_.size(); ++i) {
      if (order > 0 && g.din_is_zero(inputs_[i], order)) continue;
      terms.push_back(literal(signs_[i]) + " * " + g.in(inputs_[i], order) + (broadcast_[i] ? "[0]" : "[k]"));
    }
    const std::string y = g.out(y_, order), loop = "for (int k = 0; k < " + std::to_string(n) + "; ++k) ";
    if (terms.empty()) return g.line("std::fill(" + y + ", " + y + " + " + std::to_string(n) + ", 0.0);"), true;
    if (!any_broadcast_ && terms.size() <= 3) {  // one pass
      std::string sum = terms[0];
      for (size_t j = 1; j < terms.size(); ++j) sum += " + " + terms[j];
      return g.line(loop + y + "[k] = " + sum + ";"), true;
    }
    g.line(loop + y + "[k] = " + terms[0] + ";");
    for (size_t j = 1; j < terms.size(); ++j) g.line(loop + y + "[k] += " + terms[j] + ";");
    return true;
  }

 private:
  // One signed input of a dense sum: stride 0 broadcasts a 1x1 input.
  struct Term {
    const double* values;
    double sign;
    Index stride;
  };
  void combine(const Context& c, int order) {
    if (c.output_shape(y_).sparse) return combine_sparse(c, order);
    if (!has_sparse_input_) return combine_dense(c, order);
    auto y = order == 0 ? c.out(y_) : c.dout(y_, order);
    bool written = false;  // the first dense, full-size input is assigned, not added to zeros
    for (size_t i = 0; i < inputs_.size(); ++i) {
      if (order > 0 && c.din_is_zero(inputs_[i], order)) continue;
      if (c.input_shape(inputs_[i]).sparse) continue;
      const auto u = c.din(inputs_[i], order);
      if (u.size() != y.size()) continue;
      if (written) y.noalias() += signs_[i] * u;
      else if (signs_[i] > 0) y = u;
      else y = -u;
      written = true;
    }
    if (!written) y.setZero();
    for (size_t i = 0; i < inputs_.size(); ++i) {
      if (order > 0 && c.din_is_zero(inputs_[i], order)) continue;
      if (c.input_shape(inputs_[i]).sparse) {
        y += signs_[i] * c.din_sparse(inputs_[i], order);
        continue;
      }
      const auto u = c.din(inputs_[i], order);
      if (u.size() == 1 && y.size() != 1) y.array() += signs_[i] * u(0, 0);
    }
  }
  // Every input dense: one pass over y for one, two or three full-size terms, which is most sums.
  void combine_dense(const Context& c, int order) {
    size_t m = 0;
    for (size_t i = 0; i < inputs_.size(); ++i) {
      if (order > 0 && c.din_is_zero(inputs_[i], order)) continue;
      terms_[m++] = {c.din(inputs_[i], order).data(), signs_[i], broadcast_[i] ? 0 : 1};
    }
    auto out = order == 0 ? c.out(y_) : c.dout(y_, order);
    double* y = out.data();
    const Index n = out.size();
    const Term* t = terms_.data();
    if (!any_broadcast_ && m == 1) {  // a negation or a scaling (x' = -x)
      const double *a = t[0].values, sa = t[0].sign;
      for (Index k = 0; k < n; ++k) y[k] = sa * a[k];
      return;
    }
    if (!any_broadcast_ && m == 2) {  // the common case, in a loop the compiler vectorises
      const double *a = t[0].values, *b = t[1].values, sa = t[0].sign, sb = t[1].sign;
      for (Index k = 0; k < n; ++k) y[k] = sa * a[k] + sb * b[k];
      return;
    }
    if (!any_broadcast_ && m == 3) {
      const double *a = t[0].values, *b = t[1].values, *d = t[2].values, sa = t[0].sign, sb = t[1].sign, sd = t[2].sign;
      for (Index k = 0; k < n; ++k) y[k] = sa * a[k] + sb * b[k] + sd * d[k];
      return;
    }
    if (m == 0) return std::fill(y, y + n, 0.0);
    for (Index k = 0; k < n; ++k) y[k] = t[0].sign * t[0].values[k * t[0].stride];
    for (size_t j = 1; j < m; ++j)
      for (Index k = 0; k < n; ++k) y[k] += t[j].sign * t[j].values[k * t[j].stride];
  }
  void combine_sparse(const Context& c, int order) {
    SparseMatrix& y = order == 0 ? c.out_sparse(y_) : c.dout_sparse(y_, order);
    double* values = y.valuePtr();
    std::fill(values, values + y.nonZeros(), 0.0);
    for (size_t i = 0; i < inputs_.size(); ++i) {
      if (order > 0 && c.din_is_zero(inputs_[i], order)) continue;
      const double* x = c.din_sparse(inputs_[i], order).valuePtr();
      const std::vector<int>& map = maps_[i];
      for (size_t k = 0; k < map.size(); ++k) values[map[k]] += signs_[i] * x[k];
    }
  }

  std::vector<double> signs_;  // each input's coefficient: its sign times its weight
  std::vector<InputPort> inputs_;
  std::vector<std::vector<int>> maps_;  // sparse: input entry -> output entry
  // dense output, fixed in prepare(): a 1x1 input added to every element; a sparse input
  std::vector<char> broadcast_;
  bool has_sparse_input_ = false, any_broadcast_ = false;
  std::vector<Term> terms_;  // combine_dense()'s work list
  OutputPort y_;
};
TERMINUS_REGISTER_BLOCK(Sum, {.name = "sum",
                              .summary = "signed, weighted sum of its inputs; `a + b - c`, `a - k*b` in a diagram",
                              .formula = "y = s1*w1*u1 + s2*w2*u2 + ... (1x1 inputs broadcast; sparse if every input is sparse)",
                              .derivative_rule = "dy = s1*w1*du1 + s2*w2*du2 + ..., at every order",
                              .inputs = {{"u1..un", "same shape, or 1x1; dense or sparse"}},
                              .outputs = {{"y", "the inputs' shape"}},
                              .params = {{"signs", "\"++\"", "one + or - per input"},
                                         {"weights", "all 1", "one number per input; a constant scalar factor of a term, k in a - k*b, lands here"}},
                              .family = "math"});

// mtimes — y = a*b: the matrix product, or a scalar gain when either side is 1x1.
// A scalar times a sparse matrix stays sparse; a sparse matrix times a dense one is dense.
class MatrixProduct final : public Block {
 public:
  explicit MatrixProduct(const Params&) {
    a_ = declare_input("a");
    b_ = declare_input("b");
    y_ = declare_output("y", [this](const ShapeQuery& q) {
      Shape a = q[a_], b = q[b_];
      if (a.is_scalar() && !a.sparse) return b;
      if (b.is_scalar() && !b.sparse) return a;
      if (a.cols != b.rows) throw ShapeError("inner dimensions do not agree for a matrix product", {a_, b_});
      if (a.sparse && b.sparse) throw ShapeError("the product of two sparse matrices is not supported", {a_, b_});
      return Shape::dense(a.rows, b.cols);
    });
  }
  void prepare(const Context& c) override {
    const Shape& y = c.output_shape(y_);
    const Shape &a = c.input_shape(a_), &b = c.input_shape(b_);
    if (y.sparse) {
      scaled_ = a.sparse ? b_ : a_;  // the scalar side
      matrix_ = a.sparse ? a_ : b_;
      set_sparse_pattern(c, y_, c.in_sparse(matrix_));
      return;
    }
    if (a.sparse || b.sparse) return;
    // Both dense: the kernel follows from the shapes, the same in every context.
    rows_ = a.rows;
    inner_ = a.cols;
    cols_ = b.cols;
    kernel_ = a.size() == 1 ? Kernel::scale_b
              : b.size() == 1 ? Kernel::scale_a
              : inner_ >= 1 && inner_ <= 8 && y.size() <= 64 ? Kernel::small
                                                              : Kernel::eigen;
    small_ = kernel_ == Kernel::small ? small_product_for(inner_) : nullptr;
  }
  // A scalar times a matrix: element-wise on both. A sparse A times a dense b: y(i, k) on
  // b(j, k) where A(i, j) is stored (on A itself, all). Two dense matrices: all on all.
  Dependence dependence(const Context& c, PortRef of, PortRef on) const override {
    (void)of;
    if (kernel_ == Kernel::scale_a || kernel_ == Kernel::scale_b) return Dependence::elementwise;
    const bool sparse_times_dense = c.input_shape(a_).sparse && !c.input_shape(b_).sparse && !c.output_shape(y_).sparse;
    return sparse_times_dense && on.index == b_.index ? Dependence::pattern : Dependence::all;
  }
  void dependence_pattern(const Context& c, PortRef, PortRef, std::vector<std::vector<Index>>& rows) const override {
    const SparseMatrix& a = c.in_sparse(a_);
    const Index cols = c.input_shape(b_).cols, b_rows = a.cols();
    rows.assign(static_cast<size_t>(a.rows() * cols), {});
    for (Index k = 0; k < cols; ++k)
      for (Index j = 0; j < a.outerSize(); ++j)
        for (SparseMatrix::InnerIterator it(a, j); it; ++it) rows[static_cast<size_t>(it.row() + a.rows() * k)].push_back(j + b_rows * k);
  }
  void output(const Context& c) override {
    if (kernel_ == Kernel::small) return small_(c.in(a_).data(), c.in(b_).data(), c.out(y_).data(), rows_, cols_, 1.0, false);  // the hot case, one call deep
    if (kernel_ != Kernel::none) return dense_product(c.in(a_), c.in(b_), c.out(y_), 1.0, false);
    if (c.output_shape(y_).sparse) {
      SparseMatrix& y = c.out_sparse(y_);
      std::fill(y.valuePtr(), y.valuePtr() + y.nonZeros(), 0.0);
      scale_sparse(c.in(scaled_)(0, 0), c.in_sparse(matrix_), y);
      return;
    }
    product(c, 0, 0, c.out(y_), false, 1.0);
  }
  // Leibniz: d^k(ab) = sum_j C(k, j) d^j a * d^(k-j) b
  void output_derivative(const Context& c, int order) override {
    const bool sparse = c.output_shape(y_).sparse;
    if (sparse) {
      SparseMatrix& y = c.dout_sparse(y_, order);
      std::fill(y.valuePtr(), y.valuePtr() + y.nonZeros(), 0.0);
    }
    bool written = false;
    for (int j = 0; j <= order; ++j) {
      if ((j > 0 && c.din_is_zero(a_, j)) || (order - j > 0 && c.din_is_zero(b_, order - j))) continue;
      if (sparse) {
        const int js = scaled_.index == a_.index ? j : order - j;
        scale_sparse(binomial(order, j) * c.din(scaled_, js)(0, 0), c.din_sparse(matrix_, order - js), c.dout_sparse(y_, order));
      } else {
        product(c, j, order - j, c.dout(y_, order), written, binomial(order, j));
        written = true;
      }
    }
    if (!sparse && !written) c.dout(y_, order).setZero();
  }
  int derivative_order() const override { return any_order; }
  // output() and the Leibniz sum of output_derivative(), each term by dense_product()'s kernel.
  bool emit(Emitter& g, const Emission& what) const override {
    if (kernel_ == Kernel::none) return false;  // a sparse operand
    g.include("kernels/small_product.hpp");
    const int order = what.order;
    const std::string y = g.out(y_, order);
    bool written = false;
    for (int j = 0; j <= order; ++j) {
      if ((j > 0 && g.din_is_zero(a_, j)) || (order - j > 0 && g.din_is_zero(b_, order - j))) continue;
      g.line(product_code(g.in(a_, j), g.in(b_, order - j), y, g.output_shape(y_).size(), order == 0 ? 1.0 : binomial(order, j), written));
      written = true;
    }
    if (!written) g.line(zero_code(y, g.output_shape(y_).size()));
    return true;
  }

 private:
  enum class Kernel { none, scale_a, scale_b, small, eigen };  // none: a sparse operand
  using SmallProduct = void (*)(const double*, const double*, double*, Index, Index, double, bool);

  static void scale_sparse(double s, const SparseMatrix& x, SparseMatrix& y) {
    const double* in = x.valuePtr();
    double* out = y.valuePtr();
    for (Index k = 0; k < y.nonZeros(); ++k) out[k] += s * in[k];
  }
  // y (+)= weight * d^ja a * d^jb b, with dense or sparse operands
  void product(const Context& c, int ja, int jb, View y, bool accumulate, double weight) const {
    if (kernel_ != Kernel::none) return dense_product(c.din(a_, ja), c.din(b_, jb), y, weight, accumulate);
    if (!accumulate) y.setZero();
    if (c.input_shape(a_).sparse) y.noalias() += weight * (c.din_sparse(a_, ja) * c.din(b_, jb));
    else y.noalias() += weight * (c.din(a_, ja) * c.din_sparse(b_, jb));
  }
  void dense_product(ConstView a, ConstView b, View y, double weight, bool accumulate) const {
    switch (kernel_) {
      case Kernel::scale_b: return scale(weight * a(0, 0), b, y, accumulate);
      case Kernel::scale_a: return scale(weight * b(0, 0), a, y, accumulate);
      case Kernel::small: return small_(a.data(), b.data(), y.data(), rows_, cols_, weight, accumulate);
      default:
        if (accumulate) y.noalias() += weight * (a * b);
        else y.noalias() = weight * (a * b);
    }
  }
  // dense_product() in generated code
  std::string product_code(const std::string& a, const std::string& b, const std::string& y, Index size, double weight, bool accumulate) const {
    const std::string w = literal(weight), acc = accumulate ? "true" : "false", n = std::to_string(size);
    switch (kernel_) {
      case Kernel::scale_b: return std::string(kernel_prefix) + "scale(" + w + " * " + a + "[0], " + b + ", " + y + ", " + n + ", " + acc + ");";
      case Kernel::scale_a: return std::string(kernel_prefix) + "scale(" + w + " * " + b + "[0], " + a + ", " + y + ", " + n + ", " + acc + ");";
      case Kernel::small:
        return std::string(kernel_prefix) + "small_product<" + std::to_string(std::min<Index>(inner_, 8)) + ">(" + a + ", " + b + ", " + y + ", " +
               std::to_string(rows_) + ", " + std::to_string(cols_) + ", " + w + ", " + acc + ");";
      default:
        return writable_matrix_view(y, rows_, cols_) + ".noalias() " + (accumulate ? "+=" : "=") + " " + w + " * (" + matrix_view(a, rows_, inner_) +
               " * " + matrix_view(b, inner_, cols_) + ");";
    }
  }
  // y (+)= s x, in one pass
  static void scale(double s, ConstView x, View y, bool accumulate) { kernels::scale(s, x.data(), y.data(), y.size(), accumulate); }
  static SmallProduct small_product_for(Index inner) {
    switch (inner) {
      case 1: return kernels::small_product<1>;
      case 2: return kernels::small_product<2>;
      case 3: return kernels::small_product<3>;
      case 4: return kernels::small_product<4>;
      case 5: return kernels::small_product<5>;
      case 6: return kernels::small_product<6>;
      case 7: return kernels::small_product<7>;
      default: return kernels::small_product<8>;
    }
  }

  Kernel kernel_ = Kernel::none;
  SmallProduct small_ = nullptr;
  Index rows_ = 0, inner_ = 0, cols_ = 0;
  InputPort a_, b_;
  InputPort scaled_, matrix_;  // for a scalar times a sparse matrix
  OutputPort y_;
};
TERMINUS_REGISTER_BLOCK(MatrixProduct, {.name = "mtimes",
                                        .summary = "matrix product, or scalar gain when a side is 1x1; `a*b`",
                                        .formula = "y = a*b (scalar*sparse is sparse; sparse*dense is dense)",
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
  // A scalar k: element-wise; a matrix: y(i, j) on u(l, j) where k(i, l) is nonzero.
  Dependence dependence(const Context&, PortRef, PortRef) const override {
    return k_.size() == 1 ? Dependence::elementwise : Dependence::pattern;
  }
  void dependence_pattern(const Context& c, PortRef, PortRef, std::vector<std::vector<Index>>& rows) const override {
    const Index u_rows = c.input_shape(u_).rows, cols = c.input_shape(u_).cols;
    rows.assign(static_cast<size_t>(k_.rows() * cols), {});
    for (Index j = 0; j < cols; ++j)
      for (Index i = 0; i < k_.rows(); ++i)
        for (Index l = 0; l < u_rows; ++l)
          if (k_(i, l) != 0) rows[static_cast<size_t>(i + k_.rows() * j)].push_back(l + u_rows * j);
  }
  void output(const Context& c) override { apply(c.in(u_), c.out(y_)); }
  void output_derivative(const Context& c, int order) override { apply(c.din(u_, order), c.dout(y_, order)); }
  int derivative_order() const override { return any_order; }
  bool emit(Emitter& g, const Emission& what) const override {
    if (k_.size() != 1) return false;  // a matrix gain: Eigen's product of a Matrix, not written out
    g.line("for (int k = 0; k < " + std::to_string(g.output_shape(y_).size()) + "; ++k) " + g.out(y_, what.order) + "[k] = " + literal(k_(0, 0)) +
           " * " + g.in(u_, what.order) + "[k];");
    return true;
  }

 private:
  void apply(ConstView u, View y) const {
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
  // Element i of the result from element i of each argument (Jacobian sparsity).
  Dependence dependence(const Context&, PortRef, PortRef) const override { return Dependence::elementwise; }
  void output(const Context& c) override {
    c.out(y_).setZero();
    accumulate(c.in(a_), c.in(b_), c.out(y_), 1.0);
  }
  void output_derivative(const Context& c, int order) override {
    auto y = c.dout(y_, order);
    y.setZero();
    for (int j = 0; j <= order; ++j) {
      if ((j > 0 && c.din_is_zero(a_, j)) || (order - j > 0 && c.din_is_zero(b_, order - j))) continue;
      accumulate(c.din(a_, j), c.din(b_, order - j), y, binomial(order, j));
    }
  }
  int derivative_order() const override { return any_order; }
  // y = 0, then accumulate() of each Leibniz term.
  bool emit(Emitter& g, const Emission& what) const override {
    const Shape y = g.output_shape(y_);
    const std::string out = g.out(y_, what.order), loop = "for (int k = 0; k < " + std::to_string(y.size()) + "; ++k) ";
    g.line(zero_code(out, y.size()));
    for (int j = 0; j <= what.order; ++j) {
      if ((j > 0 && g.din_is_zero(a_, j)) || (what.order - j > 0 && g.din_is_zero(b_, what.order - j))) continue;
      const std::string a = g.in(a_, j), b = g.in(b_, what.order - j), w = literal(what.order == 0 ? 1.0 : binomial(what.order, j));
      if (g.input_shape(a_).size() == 1 && y.size() != 1) g.line(loop + out + "[k] += (" + w + " * " + a + "[0]) * " + b + "[k];");
      else if (g.input_shape(b_).size() == 1 && y.size() != 1) g.line(loop + out + "[k] += (" + w + " * " + b + "[0]) * " + a + "[k];");
      else g.line(loop + out + "[k] += " + w + " * " + a + "[k] * " + b + "[k];");
    }
    return true;
  }

 private:
  static void accumulate(ConstView a, ConstView b, View y, double w) {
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

// transpose — y = u'; a sparse u gives a sparse transpose.
class Transpose final : public Block {
 public:
  explicit Transpose(const Params&) {
    u_ = declare_input("u");
    y_ = declare_output("y", [this](const ShapeQuery& q) { return Shape{q[u_].cols, q[u_].rows, q[u_].sparse}; });
  }
  void prepare(const Context& c) override {
    if (!c.input_shape(u_).sparse) return;
    SparseMatrix pattern = pattern_of(c.in_sparse(u_)).transpose();
    pattern.makeCompressed();
    map_ = position_map(c.in_sparse(u_), pattern, true);
    set_sparse_pattern(c, y_, pattern);
  }
  void output(const Context& c) override { apply(c, 0); }
  void output_derivative(const Context& c, int order) override { apply(c, order); }
  int derivative_order() const override { return any_order; }
  bool emit(Emitter& g, const Emission& what) const override {
    const Shape u = g.input_shape(u_);
    if (u.sparse) return false;
    std::vector<Index> from;  // y(j, i) = u(i, j)
    for (Index i = 0; i < u.rows; ++i)
      for (Index j = 0; j < u.cols; ++j) from.push_back(i + j * u.rows);
    g.line(gather_code(g.out(y_, what.order), g.in(u_, what.order), from));
    return true;
  }

 private:
  void apply(const Context& c, int order) {
    if (!c.input_shape(u_).sparse) {
      (order == 0 ? c.out(y_) : c.dout(y_, order)).noalias() = c.din(u_, order).transpose();
      return;
    }
    const double* x = c.din_sparse(u_, order).valuePtr();
    double* y = (order == 0 ? c.out_sparse(y_) : c.dout_sparse(y_, order)).valuePtr();
    for (size_t k = 0; k < map_.size(); ++k) y[map_[k]] = x[k];
  }
  std::vector<int> map_;
  InputPort u_;
  OutputPort y_;
};
TERMINUS_REGISTER_BLOCK(Transpose, {.name = "transpose",
                                    .summary = "matrix transpose; `u'`",
                                    .formula = "y = u' (sparse stays sparse)",
                                    .derivative_rule = "dy = du'",
                                    .inputs = {{"u", "m x n"}},
                                    .outputs = {{"y", "n x m"}},
                                    .family = "math"});

// concat — block matrix [u1, u2; u3, u4]: `layout` gives how many blocks each block row
// holds. If any block is sparse the result is sparse (dense blocks enter whole).
class Concat final : public Block {
 public:
  explicit Concat(const Params& p) {
    Matrix layout = p.matrix("layout");
    if (layout.size() == 0 || (layout.rows() != 1 && layout.cols() != 1))
      throw ParameterError("layout", "parameter 'layout' must be a vector of block counts per row");
    for (Index i = 0; i < layout.size(); ++i) {
      double n = layout(i);
      if (n < 1 || n != std::floor(n) || n > 100000) throw ParameterError("layout", "parameter 'layout' entries must be whole numbers >= 1");
      std::vector<InputPort> row;
      for (int j = 0; j < static_cast<int>(n); ++j) row.push_back(declare_input("u" + std::to_string(input_count() + 1)));
      rows_.push_back(row);
    }
    y_ = declare_output("y", [this](const ShapeQuery& q) {
      Index total_rows = 0, width = -1;
      bool sparse = false;
      for (const auto& row : rows_) {
        Index height = q[row[0]].rows, row_width = 0;
        for (InputPort u : row) {
          if (q[u].rows != height) throw ShapeError("blocks in one row of [ ] must have the same number of rows", {row[0], u});
          row_width += q[u].cols;
          sparse = sparse || q[u].sparse;
        }
        if (width >= 0 && row_width != width) throw ShapeError("rows of [ ] must have the same number of columns", {rows_[0][0], row[0]});
        width = row_width;
        total_rows += height;
      }
      return Shape{total_rows, width, sparse};
    });
  }
  void prepare(const Context& c) override {
    if (!c.output_shape(y_).sparse) {
      for_each_block(c, [&](InputPort u, Index r, Index col) {
        const Index stride = c.output_shape(y_).rows;
        placements_.push_back({u, c.input_shape(u).rows, c.input_shape(u).cols, r + col * stride, stride});
      });
      return;
    }
    std::vector<Eigen::Triplet<double>> entries;
    for_each_block(c, [&](InputPort u, Index r, Index col) {
      const Shape& s = c.input_shape(u);
      if (s.sparse) {
        for (Index j = 0; j < s.cols; ++j)
          for (SparseMatrix::InnerIterator it(c.in_sparse(u), j); it; ++it) entries.emplace_back(r + it.row(), col + it.col(), 1.0);
      } else {
        for (Index j = 0; j < s.cols; ++j)
          for (Index i = 0; i < s.rows; ++i) entries.emplace_back(r + i, col + j, 1.0);
      }
    });
    const Shape& out = c.output_shape(y_);
    SparseMatrix pattern(out.rows, out.cols);
    pattern.setFromTriplets(entries.begin(), entries.end());
    pattern.makeCompressed();
    maps_.resize(input_count());
    for_each_block(c, [&](InputPort u, Index r, Index col) {
      const Shape& s = c.input_shape(u);
      if (s.sparse) {
        std::vector<int> map;
        map.reserve(static_cast<size_t>(c.in_sparse(u).nonZeros()));
        for (Index j = 0; j < s.cols; ++j)
          for (SparseMatrix::InnerIterator it(c.in_sparse(u), j); it; ++it) map.push_back(position_in(pattern, r + it.row(), col + it.col()));
        maps_[u.index] = std::move(map);
      } else {
        maps_[u.index] = dense_block_map(s.rows, s.cols, r, col, pattern);
      }
    });
    set_sparse_pattern(c, y_, pattern);
  }
  void output(const Context& c) override { place(c, 0); }
  void output_derivative(const Context& c, int order) override { place(c, order); }
  int derivative_order() const override { return any_order; }
  // place(): each block where prepare() put it, or zeros for a derivative known to be 0.
  bool emit(Emitter& g, const Emission& what) const override {
    if (g.output_shape(y_).sparse) return false;
    const std::string y = g.out(y_, what.order);
    for (const Placement& p : placements_) {
      std::vector<Index> to;
      for (Index j = 0; j < p.cols; ++j)
        for (Index i = 0; i < p.rows; ++i) to.push_back(p.offset + j * p.stride + i);
      if (what.order > 0 && g.din_is_zero(p.port, what.order)) {
        for (Index k : to) g.line(y + "[" + std::to_string(k) + "] = 0.0;");
        continue;
      }
      g.line(scatter_code(y, g.in(p.port, what.order), to));
    }
    return true;
  }

 private:
  static int position_in(const SparseMatrix& m, Index row, Index col) {
    const int* begin = m.innerIndexPtr() + m.outerIndexPtr()[col];
    const int* end = m.innerIndexPtr() + m.outerIndexPtr()[col + 1];
    return static_cast<int>(std::lower_bound(begin, end, static_cast<int>(row)) - m.innerIndexPtr());
  }
  template <class F>
  void for_each_block(const Context& c, F&& f) const {
    Index r = 0;
    for (const auto& row : rows_) {
      Index col = 0;
      for (InputPort u : row) {
        f(u, r, col);
        col += c.input_shape(u).cols;
      }
      r += c.input_shape(row[0]).rows;
    }
  }
  void place(const Context& c, int order) {
    if (c.output_shape(y_).sparse) {
      double* y = (order == 0 ? c.out_sparse(y_) : c.dout_sparse(y_, order)).valuePtr();
      for (const auto& row : rows_)
        for (InputPort u : row) {
          const std::vector<int>& map = maps_[u.index];
          const bool zero = order > 0 && c.din_is_zero(u, order);
          const double* x = zero ? nullptr : c.input_shape(u).sparse ? c.din_sparse(u, order).valuePtr() : c.din(u, order).data();
          for (size_t k = 0; k < map.size(); ++k) y[map[k]] = zero ? 0.0 : x[k];
        }
      return;
    }
    double* y = (order == 0 ? c.out(y_) : c.dout(y_, order)).data();
    for (const Placement& p : placements_) {
      const bool zero = order > 0 && c.din_is_zero(p.port, order);
      const double* x = zero ? nullptr : c.din(p.port, order).data();
      if (p.rows * p.cols == 1) {  // [a, b; c, d] of scalars, the usual A(t)
        y[p.offset] = zero ? 0.0 : x[0];
        continue;
      }
      for (Index j = 0; j < p.cols; ++j) {  // a plain loop: most blocks are a few elements
        double* column = y + p.offset + j * p.stride;
        for (Index i = 0; i < p.rows; ++i) column[i] = zero ? 0.0 : x[i + j * p.rows];
      }
    }
  }
  // Where each input goes in a dense output, fixed in prepare().
  struct Placement {
    InputPort port;
    Index rows, cols;
    Index offset, stride;  // of the block's first element in the output, and between its columns
  };
  std::vector<Placement> placements_;
  std::vector<std::vector<InputPort>> rows_;
  std::vector<std::vector<int>> maps_;  // sparse output: input entry -> output entry
  OutputPort y_;
};
TERMINUS_REGISTER_BLOCK(Concat, {.name = "concat",
                                 .summary = "block matrix from its inputs, row by row; `[a, b; c, d]`",
                                 .formula = "y = [u1, u2, ...; ...] (sparse if any block is sparse)",
                                 .derivative_rule = "dy = [du1, du2, ...; ...], at every order",
                                 .inputs = {{"u1..un", "blocks, in row-major order"}},
                                 .outputs = {{"y", "the assembled matrix"}},
                                 .params = {{"layout", "", "number of blocks in each block row, e.g. [2, 2]"}},
                                 .family = "math"});

}  // namespace
}  // namespace terminus

namespace terminus {
namespace {

// index — selected elements of a signal: X(i), X(i, j), X(:, j), with 1-based indices.
class Selection final : public Block {
 public:
  explicit Selection(const Params& p) {
    if (p.has("elements")) {
      linear_ = true;
      if (p.has("rows") || p.has("cols")) throw ParameterError("elements", "give either 'elements' or 'rows'/'cols'");
      all_elements_ = std::holds_alternative<std::string>(p.values().at("elements"));
      if (all_elements_) {
        if (p.text("elements") != ":") throw ParameterError("elements", "parameter 'elements' must be indices or \":\"");
      } else {
        elements_ = indices(p, "elements");
      }
    } else {
      if (p.has("rows")) rows_ = indices(p, "rows");
      if (p.has("cols")) cols_ = indices(p, "cols");
    }
    u_ = declare_input("u");
    y_ = declare_output("y", [this](const ShapeQuery& q) {
      Shape u = q[u_];
      if (linear_) {
        Index n = all_elements_ ? u.size() : static_cast<Index>(elements_.size());
        return u.rows == 1 && !all_elements_ ? Shape::dense(1, n) : Shape::dense(n, 1);
      }
      return Shape::dense(rows_ ? rows_->size() : u.rows, cols_ ? cols_->size() : u.cols);
    });
  }
  void check_shapes(const ShapeQuery& q) const override {
    Shape u = q[u_];
    if (u.sparse) throw ShapeError("indexing a sparse matrix is not supported", {u_});
    auto check = [&](const std::vector<Index>& list, Index bound, const char* what) {
      for (auto i : list)
        if (i >= bound) throw ShapeError(std::string(what) + " " + std::to_string(i + 1) + " is out of bounds for a " + u.str() + " signal", {u_});
    };
    if (linear_) check(elements_, u.size(), "index");
    if (rows_) check(*rows_, u.rows, "row index");
    if (cols_) check(*cols_, u.cols, "column index");
  }
  void output(const Context& c) override { select(c.in(u_), c.out(y_)); }
  void output_derivative(const Context& c, int order) override { select(c.din(u_, order), c.dout(y_, order)); }
  int derivative_order() const override { return any_order; }
  bool emit(Emitter& g, const Emission& what) const override {
    const Shape u = g.input_shape(u_), y = g.output_shape(y_);
    std::vector<Index> from;  // select()'s element of u for each of y, column-major
    if (linear_) {
      for (Index k = 0; k < y.size(); ++k) from.push_back(all_elements_ ? k : elements_[static_cast<size_t>(k)]);
    } else {
      for (Index j = 0; j < y.cols; ++j)
        for (Index i = 0; i < y.rows; ++i) from.push_back((rows_ ? (*rows_)[i] : i) + (cols_ ? (*cols_)[j] : j) * u.rows);
    }
    g.line(gather_code(g.out(y_, what.order), g.in(u_, what.order), from));
    return true;
  }

 private:
  static std::vector<Index> indices(const Params& p, const char* name) {
    Matrix m = p.matrix(name);
    std::vector<Index> out;
    for (Index i = 0; i < m.size(); ++i) {
      double v = m(i);
      if (v < 1 || v != std::floor(v) || v > 1e9) throw ParameterError(name, std::string("indices must be whole numbers >= 1 (they are 1-based)"));
      out.push_back(static_cast<Index>(v) - 1);
    }
    return out;
  }
  void select(ConstView u, View y) const {
    if (linear_) {
      if (all_elements_) y = u.reshaped(u.size(), 1);
      else for (size_t k = 0; k < elements_.size(); ++k) y(static_cast<Index>(k)) = u(elements_[k]);
      return;
    }
    for (Index j = 0; j < y.cols(); ++j) {
      Index cj = cols_ ? (*cols_)[j] : j;
      for (Index i = 0; i < y.rows(); ++i) y(i, j) = u(rows_ ? (*rows_)[i] : i, cj);
    }
  }
  bool linear_ = false, all_elements_ = false;
  std::vector<Index> elements_;
  std::optional<std::vector<Index>> rows_, cols_;
  InputPort u_;
  OutputPort y_;
};
TERMINUS_REGISTER_BLOCK(Selection, {.name = "index",
                                .summary = "selected elements; `X(i)`, `X(i, j)`, `X(:, j)`, 1-based as in MATLAB",
                                .formula = "y = u(rows, cols), or u(elements) in column-major order",
                                .derivative_rule = "dy = du(rows, cols), at every order",
                                .inputs = {{"u", "any dense shape"}},
                                .outputs = {{"y", "the selection"}},
                                .params = {{"rows", "all", "1-based row indices"},
                                           {"cols", "all", "1-based column indices"},
                                           {"elements", "", "1-based linear indices, or \":\" for all (a column)"}},
                                .family = "math"});

// reshape — the elements of u, column-major, as a rows x cols matrix (MATLAB's reshape);
// vec(u) is reshape(u, numel(u), 1); reshape_as(u, X), which the language writes
// reshape(u, size(X)), takes X's shape, so that a subsystem need not be told it.
class Reshape final : public Block {
 public:
  enum class To { sizes, column, like };
  explicit Reshape(const Params& p, To to) {
    if (to == To::sizes) {
      rows_ = p.integer("rows", 1, 0, 1L << 40);
      cols_ = p.integer("cols", 1, 0, 1L << 40);
    }
    u_ = declare_input("u");
    if (to == To::like) like_ = declare_input("like", Feedthrough::none);  // its shape only
    y_ = declare_output("y", [this, to](const ShapeQuery& q) {
      if (to == To::column) return Shape::dense(q[u_].size(), 1);
      if (to == To::like) {
        const Shape like = q[like_];
        if (like.size() != q[u_].size())
          throw ShapeError("cannot reshape " + std::to_string(q[u_].size()) + " elements into the " + like.str() + " of size(X)", {u_, like_});
        return Shape::dense(like.rows, like.cols);
      }
      if (rows_ * cols_ != q[u_].size())
        throw ShapeError("cannot reshape " + std::to_string(q[u_].size()) + " elements into " + std::to_string(rows_) + "x" +
                             std::to_string(cols_),
                         {u_});
      return Shape::dense(rows_, cols_);
    });
  }
  void check_shapes(const ShapeQuery& q) const override {
    if (q[u_].sparse) throw ShapeError("reshape of a sparse matrix is not supported", {u_});
  }
  void output(const Context& c) override { copy(c.in(u_), c.out(y_)); }
  void output_derivative(const Context& c, int order) override { copy(c.din(u_, order), c.dout(y_, order)); }
  bool emit(Emitter& g, const Emission& what) const override {
    g.line(copy_code(g.out(y_, what.order), g.in(u_, what.order), g.output_shape(y_).size()));
    return true;
  }
  int derivative_order() const override { return any_order; }

 private:
  static void copy(ConstView u, View y) { std::copy(u.data(), u.data() + u.size(), y.data()); }
  long rows_ = 0, cols_ = 0;
  InputPort u_, like_;
  OutputPort y_;
};

const bool reshape_registered = [] {
  BlockRegistry::instance().add({.name = "reshape",
                                 .summary = "the same elements in another shape, column-major as in MATLAB",
                                 .formula = "y = reshape(u, rows, cols)",
                                 .derivative_rule = "dy = reshape(du, rows, cols)",
                                 .inputs = {{"u", "any dense shape"}},
                                 .outputs = {{"y", "rows x cols"}},
                                 .params = {{"rows", "1", "rows"}, {"cols", "1", "columns"}},
                                 .family = "math"},
                                [](const Params& p) -> std::unique_ptr<Block> { return std::make_unique<Reshape>(p, Reshape::To::sizes); });
  BlockRegistry::instance().add({.name = "vec",
                                 .summary = "the columns of u stacked into one column",
                                 .formula = "y = u(:)",
                                 .derivative_rule = "dy = du(:)",
                                 .inputs = {{"u", "any dense shape"}},
                                 .outputs = {{"y", "numel(u) x 1"}},
                                 .family = "math"},
                                [](const Params& p) -> std::unique_ptr<Block> { return std::make_unique<Reshape>(p, Reshape::To::column); });
  BlockRegistry::instance().add({.name = "reshape_as",
                                 .summary = "the elements of u in the shape of another signal: reshape(u, size(X)) in the language",
                                 .formula = "y = reshape(u, size(like))",
                                 .derivative_rule = "dy = reshape(du, size(like))",
                                 .inputs = {{"u", "any dense shape"}, {"like", "the same number of elements; only its shape is read"}},
                                 .outputs = {{"y", "shape of like, dense"}},
                                 .family = "math"},
                                [](const Params& p) -> std::unique_ptr<Block> { return std::make_unique<Reshape>(p, Reshape::To::like); });
  return true;
}();

// rdivide — y = a ./ b, element by element (1x1 operands broadcast).
class ElementwiseDivide final : public Block {
 public:
  explicit ElementwiseDivide(const Params&) {
    a_ = declare_input("a");
    b_ = declare_input("b");
    y_ = declare_output("y", [this](const ShapeQuery& q) {
      Shape a = q[a_], b = q[b_];
      if (a.is_scalar()) return Shape::dense(b.rows, b.cols);
      if (!b.is_scalar() && !a.same_size(b)) throw ShapeError("shapes do not match for ./", {a_, b_});
      return Shape::dense(a.rows, a.cols);
    });
  }
  // Element i of the result from element i of each argument (Jacobian sparsity).
  Dependence dependence(const Context&, PortRef, PortRef) const override { return Dependence::elementwise; }
  void output(const Context& c) override { divide(c.in(a_), c, c.out(y_)); }
  // y .* b = a, so d^k y = (d^k a - sum_{j>=1} C(k, j) d^j b .* d^(k-j) y) ./ b
  void output_derivative(const Context& c, int order) override {
    auto y = c.dout(y_, order);
    if (c.din_is_zero(a_, order)) y.setZero(); else broadcast_assign(c.din(a_, order), y);
    for (int j = 1; j <= order; ++j) {
      if (c.din_is_zero(b_, j)) continue;
      const auto yj = order - j == 0 ? c.out(y_) : c.dout(y_, order - j);
      const auto bj = c.din(b_, j);
      if (bj.size() == 1) y.noalias() -= (binomial(order, j) * bj(0, 0)) * yj;
      else y.array() -= binomial(order, j) * bj.array() * yj.array();
    }
    divide(y, c, y);
  }
  int derivative_order() const override { return any_order; }

 private:
  static void broadcast_assign(ConstView a, View y) {
    if (a.size() == 1) y.setConstant(a(0, 0)); else y = a;
  }
  void divide(ConstView a, const Context& c, View y) const {
    const auto b = c.in(b_);
    if (a.data() != y.data()) broadcast_assign(a, y);
    if (b.size() == 1) y /= b(0, 0); else y.array() /= b.array();
  }
  InputPort a_, b_;
  OutputPort y_;
};
TERMINUS_REGISTER_BLOCK(ElementwiseDivide, {.name = "rdivide",
                                            .summary = "element-wise division; `a ./ b`",
                                            .formula = "y = a ./ b",
                                            .derivative_rule = "dy = (da - db .* y) ./ b (and higher orders by Leibniz)",
                                            .inputs = {{"a", "any shape, or 1x1"}, {"b", "shape of a, or 1x1"}},
                                            .outputs = {{"y", "shape of a"}},
                                            .family = "math"});

// power — y = u .^ p for a constant exponent p.
class Power final : public Block {
 public:
  explicit Power(const Params& p) : p_(p.scalar("p")), scalar_only_(p.scalar("scalar", 0.0) != 0.0) {
    u_ = declare_input("u");
    y_ = declare_output("y", shape_rules::dense_like(u_));
  }
  void check_shapes(const ShapeQuery& q) const override {
    if (scalar_only_ && !q[u_].is_scalar())
      throw ShapeError("A ^ p with p not a whole number from 1 to 64 needs a scalar A (use .^ for element-wise powers)", {u_});
  }
  // Element i of the result from element i of each argument (Jacobian sparsity).
  Dependence dependence(const Context&, PortRef, PortRef) const override { return Dependence::elementwise; }
  void output(const Context& c) override { c.out(y_) = c.in(u_).array().pow(p_).matrix(); }
  // dy = p u^(p-1) du; d2y = p(p-1) u^(p-2) du^2 + p u^(p-1) d2u
  void output_derivative(const Context& c, int order) override {
    const auto u = c.in(u_).array();
    const auto du = c.din(u_, 1).array();
    auto y = c.dout(y_, order);
    if (order == 1) {
      y = (p_ * u.pow(p_ - 1) * du).matrix();
    } else {
      y = (p_ * (p_ - 1) * u.pow(p_ - 2) * du * du).matrix();
      if (!c.din_is_zero(u_, 2)) y.array() += p_ * u.pow(p_ - 1) * c.din(u_, 2).array();
    }
  }
  int derivative_order() const override { return 2; }

 private:
  double p_;
  bool scalar_only_;
  InputPort u_;
  OutputPort y_;
};
TERMINUS_REGISTER_BLOCK(Power, {.name = "power",
                                .summary = "element-wise power with a constant exponent; `u .^ p`",
                                .formula = "y = u .^ p",
                                .derivative_rule = "dy = p u.^(p-1) .* du; second order too",
                                .inputs = {{"u", "any dense shape"}},
                                .outputs = {{"y", "shape of u"}},
                                .params = {{"p", "", "the exponent"}, {"scalar", "0", "1: require a scalar u (how `u ^ p` lowers)"}},
                                .family = "math"});

}  // namespace
}  // namespace terminus
