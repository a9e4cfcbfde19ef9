// Sparse matrices built from signals: a time-varying sparse M(t) as a user writes it.
#include "blocks/sparse_patterns.hpp"
#include "core/registry.hpp"

namespace terminus {
namespace {

// spdiags — y = diag(v), sparse: MATLAB's spdiags(v, 0, n, n) of an n x 1 signal v. Its
// pattern is the whole diagonal, fixed at compile time, so a zero element of v is a stored 0.
class SparseDiagonal final : public Block {
 public:
  explicit SparseDiagonal(const Params&) {
    v_ = declare_input("v");
    y_ = declare_output("y", [this](const ShapeQuery& q) {
      const Shape v = q[v_];
      return Shape{v.rows, v.rows, true};
    });
  }
  void check_shapes(const ShapeQuery& q) const override {
    const Shape v = q[v_];
    if (v.sparse || v.cols != 1) throw ShapeError("spdiags takes a dense column vector", {v_});
  }
  void prepare(const Context& c) override {
    SparseMatrix diagonal(c.output_shape(y_).rows, c.output_shape(y_).cols);
    diagonal.setIdentity();
    set_sparse_pattern(c, y_, diagonal);
  }
  void output(const Context& c) override { scatter(c.in(v_), c.out_sparse(y_)); }
  // d^k diag(v) = diag(d^k v)
  void output_derivative(const Context& c, int order) override {
    SparseMatrix& d = c.dout_sparse(y_, order);
    if (c.din_is_zero(v_, order)) std::fill(d.valuePtr(), d.valuePtr() + d.nonZeros(), 0.0);
    else scatter(c.din(v_, order), d);
  }
  int derivative_order() const override { return any_order; }

 private:
  // The identity's pattern stores entry i of column i at position i.
  static void scatter(ConstView v, SparseMatrix& y) { std::copy(v.data(), v.data() + v.size(), y.valuePtr()); }
  InputPort v_;
  OutputPort y_;
};
TERMINUS_REGISTER_BLOCK(SparseDiagonal, {.name = "spdiags",
                                         .summary = "sparse diagonal matrix of a vector signal; `spdiags(v)`",
                                         .formula = "y = diag(v), n x n sparse for an n x 1 v (MATLAB's spdiags(v, 0, n, n))",
                                         .derivative_rule = "d^k y = diag(d^k v)",
                                         .inputs = {{"v", "n x 1, dense"}},
                                         .outputs = {{"y", "n x n sparse, its diagonal stored"}},
                                         .family = "sources"});

}  // namespace
}  // namespace terminus
