// solve(M, B) = M \ B: the linear solve at the heart of every Zhang network.
#include "blocks/leibniz.hpp"
#include "linear/dense_lu_code.hpp"
#include "linear/linear_solvers.hpp"
#include "core/operating_point.hpp"
#include "core/registry.hpp"

#include <cmath>
#include <iterator>
#include <limits>

namespace terminus {
namespace {

// solve — X = M \ B. Dense M by LU with partial pivoting; sparse M by the factorisation the
// automatic choice makes from M at its first factorisation (KLU, UMFPACK or CHOLMOD,
// linear/factorisation_choice.hpp), by the one the `factorisation` setting forces, or by the
// one `method` names. The analysis is done once per run, the numeric factorisation at each
// evaluation. A singular M stops the run.
class Solve final : public Block {
 public:
  explicit Solve(const Params& p)
      : method_(p.choice("method", "auto", std::vector<std::string>(std::begin(factorisation_names), std::end(factorisation_names) - 1))),
        rcond_min_(p.scalar("rcond_min", 1e-14, Range::closed(0.0, 1.0))) {
    m_ = declare_input("M");
    b_ = declare_input("B");
    x_ = declare_output("X", [this](const ShapeQuery& q) {
      Shape m = q[m_], b = q[b_];
      if (!m.is_square()) throw ShapeError("the matrix of solve(M, B) must be square", {m_});
      if (m.rows != b.rows) throw ShapeError("solve(M, B) needs as many rows in B as in M", {m_, b_});
      return Shape::dense(b.rows, b.cols);
    });
  }
  void check_shapes(const ShapeQuery& q) const override {
    if (q[b_].sparse) throw ShapeError("the right-hand side of solve(M, B) must be dense", {b_});
    if ((method_ == "klu" || method_ == "umfpack" || method_ == "cholmod") && !q[m_].sparse)
      throw ShapeError("method \"" + method_ + "\" needs a sparse M; a dense M is solved by LU", {m_});
  }
  void prepare(const Context& c) override {
    const bool sparse = c.input_shape(m_).sparse;
    forced_ = method_ == "auto" && sparse ? c.options().factorisation : "auto";
    solver_ = make_linear_solver(forced_ != "auto" ? forced_ : method_, sparse, rcond_min_);
    solver_->analyse(*signal_of(c));
    rhs_.resize(c.input_shape(b_).rows, c.input_shape(b_).cols);
  }
  void output(const Context& c) override {
    solver_->factor(*signal_of(c), [&c] { c.check_interrupt(); });
    solver_->solve(c.in(b_), c.out(x_));
  }
  // d^k X = M \ (d^k B - sum_{j=1..k} C(k, j) d^j M d^(k-j) X), with M's factorisation
  void output_derivative(const Context& c, int order) override {
    if (c.din_is_zero(b_, order)) rhs_.setZero(); else rhs_ = c.din(b_, order);
    const bool sparse = c.input_shape(m_).sparse;
    for (int j = 1; j <= order; ++j) {
      if (c.din_is_zero(m_, j)) continue;
      const auto xj = order - j == 0 ? c.out(x_) : c.dout(x_, order - j);
      if (sparse) rhs_.noalias() -= binomial(order, j) * (c.din_sparse(m_, j) * xj);
      else rhs_.noalias() -= binomial(order, j) * (c.din(m_, j) * xj);
    }
    solver_->solve(rhs_, c.dout(x_, order));
  }
  int derivative_order() const override { return any_order; }
  // A dense M: its LU (linear/dense_lu_code.hpp), and each derivative's right-hand side as above.
  bool emit(Emitter& g, const Emission& what) const override {
    if (g.input_shape(m_).sparse) return false;
    const Index n = g.input_shape(m_).rows, p = g.input_shape(b_).cols;
    const auto lu = DenseLuCode::make(g, n, rcond_min_);
    if (!lu) return false;
    if (what.order == 0) {
      lu->factor(g, g.in(m_));
      lu->solve(g, g.in(b_), g.out(x_), p);
      return true;
    }
    const int order = what.order;
    const std::string rhs = g.member("Eigen::MatrixXd", "rhs", "(" + std::to_string(n) + ", " + std::to_string(p) + ")");
    g.line(g.din_is_zero(b_, order) ? rhs + ".setZero();" : rhs + " = " + matrix_view(g.in(b_, order), n, p) + ";");
    for (int j = 1; j <= order; ++j) {
      if (g.din_is_zero(m_, j)) continue;
      const std::string xj = order - j == 0 ? g.out(x_) : g.out(x_, order - j);
      g.line(rhs + ".noalias() -= " + literal(binomial(order, j)) + " * (" + matrix_view(g.in(m_, j), n, n) + " * " + matrix_view(xj, n, p) + ");");
    }
    lu->solve(g, rhs + ".data()", g.out(x_, order), p);
    return true;
  }
  bool linear_system(LinearSystemInputs& inputs) const override {
    inputs = {m_, b_};
    return true;
  }
  // At each accepted step the last factorisation was of M there: its conditioning is recorded.
  bool observes_major_steps() const override { return true; }
  void major_step(const Context& c) override {
    if (!solver_) return;
    if (solver_->rcond() < smallest_rcond_) {
      smallest_rcond_ = solver_->rcond();
      smallest_at_ = c.time();
    }
    const int sign = solver_->determinant_sign();
    if (sign != 0 && sign_ != 0 && sign != sign_) {
      ++crossings_;
      crossing_ = {previous_time_, c.time()};
    }
    if (sign != 0) sign_ = sign;
    previous_time_ = c.time();
  }
  void reset() override {
    smallest_rcond_ = std::numeric_limits<double>::infinity();
    sign_ = 0;
    crossings_ = 0;
  }
  void operating_point(const Context& c, StateArchive& a) override {
    a("smallest_rcond", smallest_rcond_);
    a("smallest_at", smallest_at_);
    a("previous_time", previous_time_);
    a("sign", sign_);
    a("crossings", crossings_);
    a("crossing_from", crossing_.first);
    a("crossing_to", crossing_.second);
    if (solver_) solver_->operating_point(a, *signal_of(c));
  }
  std::vector<std::string> remarks() const override {
    if (forced_ != "auto") return {"factorisation " + forced_ + " (the factorisation setting)"};
    return solver_ ? solver_->remarks() : std::vector<std::string>{};
  }
  std::vector<BlockStatistic> statistics() const override {
    if (!solver_) return {};
    std::vector<BlockStatistic> s = solver_->statistics();
    if (std::isfinite(smallest_rcond_)) {
      s.push_back({conditioning_statistics::smallest_rcond, smallest_rcond_});
      s.push_back({conditioning_statistics::time, smallest_at_});
    }
    if (crossings_ > 0) {
      s.push_back({conditioning_statistics::singular_crossings, static_cast<double>(crossings_)});
      s.push_back({conditioning_statistics::crossing_from, crossing_.first});
      s.push_back({conditioning_statistics::crossing_to, crossing_.second});
    }
    return s;
  }

 private:
  // The input M's signal (the Context gives dense or sparse views of it; the solvers take both).
  const Signal* signal_of(const Context& c) const { return c.input_signal(m_); }

  std::string method_;
  std::string forced_ = "auto";  // the factorisation setting's, where it applies
  double rcond_min_;
  double smallest_rcond_ = std::numeric_limits<double>::infinity(), smallest_at_ = 0, previous_time_ = 0;
  int sign_ = 0;  // of det M at the last accepted step (0: not known)
  long crossings_ = 0;
  std::pair<double, double> crossing_;
  std::unique_ptr<LinearSolver> solver_;
  Matrix rhs_;
  InputPort m_, b_;
  OutputPort x_;
};
TERMINUS_REGISTER_BLOCK(Solve, {.name = "solve",
                                .summary = "linear solve; `M \\ B`",
                                .formula = "X = M \\ B: dense LU (Eigen); sparse KLU, UMFPACK or (SPD) CHOLMOD, chosen from M",
                                .derivative_rule = "dX = M \\ (dB - dM*X), reusing the factorisation of M",
                                .inputs = {{"M", "n x n, dense or sparse"}, {"B", "n x p, dense"}},
                                .outputs = {{"X", "n x p"}},
                                .params = {{"method", "\"auto\"", "\"auto\" (LU if M is dense; if sparse, the `factorisation` setting's, else chosen from M: KLU where it fills in little, CHOLMOD if symmetric with a positive diagonal, UMFPACK otherwise), \"lu\", \"klu\", \"umfpack\", \"cholmod\" (M SPD)"},
                                           {"rcond_min", "1e-14", "smallest reciprocal condition estimate accepted"}},
                                .family = "linalg"});

}  // namespace
}  // namespace terminus
