#include "linear/dense_lu_code.hpp"

#include "linear/dense_lu.hpp"

namespace terminus {

namespace {
std::string fixed_type(Index rows, Index cols) {
  return "Eigen::Matrix<double, " + std::to_string(rows) + ", " + std::to_string(cols) + ">";
}
}  // namespace

std::optional<DenseLuCode> DenseLuCode::make(Emitter& g, Index n, double rcond_min, const std::string& stem) {
  const DenseLuKind kind = dense_lu_kind(n);
  if (kind == DenseLuKind::blocked) return std::nullopt;
  g.include("<Eigen/LU>");
  g.include("kernels/lu_condition.hpp");
  const bool fixed = kind == DenseLuKind::fixed;
  const std::string type = "Eigen::PartialPivLU<" + (fixed ? fixed_type(n, n) : std::string("Eigen::MatrixXd")) + ">";
  return DenseLuCode(g.member(type, stem, "(" + std::to_string(n) + ")"), n, fixed, rcond_min);
}

// PivotedLu::factor()
void DenseLuCode::factor(Emitter& g, const std::string& m) const {
  const std::string n = std::to_string(n_);
  g.line(name_ + ".compute(" + (fixed_ ? "Eigen::Map<const " + fixed_type(n_, n_) + ">(" + m + ")" : matrix_view(m, n_, n_)) + ");");
  g.fault_if("!(" + std::string(kernel_prefix) + "reciprocal_condition(" + name_ + ") >= " + literal(rcond_min_) + ")", "matrix is singular");
}

// PivotedLu::solve(): a fixed-size LU column by column, as Eigen unrolls vector solves only
void DenseLuCode::solve(Emitter& g, const std::string& rhs, const std::string& x, Index cols) const {
  const std::string n = std::to_string(n_);
  if (fixed_) {
    const std::string column = fixed_type(n_, 1);
    g.line("for (int j = 0; j < " + std::to_string(cols) + "; ++j)\n  Eigen::Map<" + column + ">(" + x + " + j * " + n + ") = " + name_ +
           ".solve(Eigen::Map<const " + column + ">(" + rhs + " + j * " + n + "));");
  } else {
    g.line(writable_matrix_view(x, n_, cols) + ".noalias() = " + name_ + ".solve(" + matrix_view(rhs, n_, cols) + ");");
  }
}

}  // namespace terminus
