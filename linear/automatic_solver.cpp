// solve's method = "auto" for a sparse M: the factorisation is chosen at the first one, when
// M's values are known (linear/factorisation_choice.hpp), and kept for the run; a matrix
// chosen for CHOLMOD that turns out not to be positive definite is given to UMFPACK then.
#include "linear/factorisation_choice.hpp"
#include "linear/linear_solvers.hpp"
#include "core/operating_point.hpp"

namespace terminus {
namespace {

class AutomaticSolver final : public LinearSolver {
 public:
  explicit AutomaticSolver(double rcond_min) : rcond_min_(rcond_min) {}
  void analyse(const Signal&) override {}
  void factor(const Signal& m, const std::function<void()>& pause) override {
    if (!chosen_) {
      choice_ = choose_factorisation(estimate_factorisation(m.sparse));
      use(choice_.method, m);
    }
    ++factorisations_;
    try {
      chosen_->factor(m, pause);
    } catch (const NotPositiveDefinite&) {
      fallback_ = "not positive definite at factorisation " + std::to_string(factorisations_) + ": UMFPACK from then on";
      use("umfpack", m);
      chosen_->factor(m, pause);
    }
    rcond_ = chosen_->rcond();
  }
  void solve(ConstView rhs, View x) override { chosen_->solve(rhs, x); }
  // The method chosen (and any fallback), then the chosen solver's own.
  void operating_point(StateArchive& a, const Signal& m) override {
    LinearSolver::operating_point(a, m);
    std::string in_use = !chosen_ ? "" : fallback_.empty() ? choice_.method : "umfpack";
    a("chosen", in_use);
    a("choice", choice_.method);
    a("reason", choice_.reason);
    a("fallback", fallback_);
    a("factorisations", factorisations_);
    if (in_use.empty()) return;
    if (a.restoring()) use(in_use, m);
    chosen_->operating_point(a, m);
  }
  int determinant_sign() const override { return chosen_ ? chosen_->determinant_sign() : 0; }
  std::vector<BlockStatistic> statistics() const override { return chosen_ ? chosen_->statistics() : std::vector<BlockStatistic>{}; }
  std::vector<std::string> remarks() const override {
    if (!chosen_) return {};
    std::vector<std::string> r = {"factorisation " + choice_.method + " (automatic): " + choice_.reason};
    if (!fallback_.empty()) r.push_back(fallback_);
    return r;
  }

 private:
  void use(const std::string& method, const Signal& m) {
    chosen_ = make_linear_solver(method, true, rcond_min_);
    chosen_->analyse(m);
  }
  double rcond_min_;
  FactorisationChoice choice_;
  std::unique_ptr<LinearSolver> chosen_;
  std::string fallback_;
  long factorisations_ = 0;
};

}  // namespace

std::unique_ptr<LinearSolver> make_automatic_solver(double rcond_min) { return std::make_unique<AutomaticSolver>(rcond_min); }

}  // namespace terminus
