// The discrete-time ZNN library (diagrams/lib/dtznn.tdl) against the published facts of its
// formulas: the Taylor-Zhang characteristic polynomial's stability and spectral radius, and the
// steady residuals O(tau^3) (Taylor-Zhang) and O(tau^2) (Euler).
#include "tests/support/diagram_helpers.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <cmath>

using namespace terminus;
using namespace terminus::testing;

namespace {

const std::string library = "use \"" + source_path("diagrams/lib/dtznn.tdl") + "\"\n";

// |A X[k] - I|_F at each hit of the Taylor-Zhang DTZNN on a constant A: the linear design,
// whose error follows e[k+1] = (1.5 - h) e[k] - e[k-1] + 0.5 e[k-2] exactly.
std::vector<double> linear_design_residuals(double h, int hits) {
  auto r = run_text(library + "param h = " + std::to_string(h) +
                    "\nA = [2, 1; -1, 2]\nX = dtznn_taylor(f, initial = zeros(2, 2), tau = 0.01, h = h)\nf = A*X - eye(2)\n"
                    "residual = norm(f)\nlog residual\nsimulate stop = " + std::to_string(0.01 * hits) + ", solver = ode1, step = 0.01\n");
  EXPECT_EQ(r.summary.status, RunStatus::completed) << r.summary.message;
  return r.log.find("residual")->values;
}

// The spectral radius of z^3 + (h - 1.5) z^2 + z - 0.5, from its companion matrix's eigenvalues.
double spectral_radius(double h) {
  Matrix companion = Matrix::Zero(3, 3);
  companion.row(0) << 1.5 - h, -1, 0.5;
  companion(1, 0) = companion(2, 1) = 1;
  return Eigen::EigenSolver<Matrix>(companion).eigenvalues().cwiseAbs().maxCoeff();
}

TEST(DtznnTaylor, DivergesForHAboveOneAndConvergesBelow) {
  const auto above = linear_design_residuals(1.05, 2000), below = linear_design_residuals(0.95, 2000);
  EXPECT_GT(spectral_radius(1.05), 1);
  EXPECT_LT(spectral_radius(0.95), 1);
  // rho^2000: 1.0098^2000 = 3e8 and 0.9898^2000 = 1e-9, from |E[0]| = sqrt(2)
  EXPECT_GT(above.back(), 1e6);
  EXPECT_LT(below.back(), 1e-6);
}

TEST(DtznnTaylor, ContractsAtTheSpectralRadiusAtHEqualTo0_24) {
  const auto e = linear_design_residuals(0.24, 120);
  // the slope of ln |E[k]| over k = 10..110, fitted by least squares
  double sk = 0, sy = 0, skk = 0, sky = 0, n = 0;
  for (int k = 10; k <= 110; ++k) {
    const double y = std::log(e[static_cast<size_t>(k)]);
    sk += k, sy += y, skk += k * k, sky += k * y, n += 1;
  }
  const double observed = std::exp((n * sky - sk * sy) / (n * skk - sk * sk));
  EXPECT_NEAR(spectral_radius(0.24), 0.7938, 5e-5);  // the published value
  EXPECT_NEAR(observed / 0.7938, 1.0, 0.01);
  // and h = 0.24 is the fastest: the radius is larger either side
  EXPECT_GT(spectral_radius(0.2), spectral_radius(0.24));
  EXPECT_GT(spectral_radius(0.3), spectral_radius(0.24));
}

// max |A(t_k) X[k] - I|_F over the last quarter of [0, 4], for the time-varying inverse.
double steady_residual(const std::string& method, double tau) {
  auto r = run_file(source_path("examples/dtznn/inverse_" + method + ".tdl"), {{"tau", std::to_string(tau)}});
  EXPECT_EQ(r.summary.status, RunStatus::completed) << r.summary.message;
  double worst = 0;
  for (size_t k = 0; k < r.log.times.size(); ++k)
    if (r.log.times[k] >= 3) worst = std::max(worst, r.log.find("residual")->values[k]);
  return worst;
}

TEST(DtznnTaylor, ItsSteadyResidualFallsAsTauCubedAndEulersAsTauSquared) {
  const double taylor[] = {steady_residual("taylor", 0.01), steady_residual("taylor", 0.001), steady_residual("taylor", 0.0001)};
  const double euler[] = {steady_residual("euler", 0.01), steady_residual("euler", 0.001), steady_residual("euler", 0.0001)};
  for (int i = 0; i < 2; ++i) {
    EXPECT_NEAR(std::log10(taylor[i] / taylor[i + 1]), 3, 0.1) << taylor[i] << " then " << taylor[i + 1];
    EXPECT_NEAR(std::log10(euler[i] / euler[i + 1]), 2, 0.1) << euler[i] << " then " << euler[i + 1];
  }
  EXPECT_LT(taylor[2], 1e-10);
}

// The Euler DTZNN on a 4-variable nonlinear system, from f alone, is the hand-written formula
// with its Jacobian written out, and its residual falls as tau^2 for each h.
TEST(DtznnEuler, OnANonlinearSystemIsTheHandWrittenFormulaAndItsResidualIsOfOrderTauSquared) {
  for (double h : {0.1, 0.15, 0.2}) {
    double residual[2];
    for (int i = 0; i < 2; ++i) {
      const double tau = i == 0 ? 0.01 : 0.001;
      auto r = run_file(source_path("examples/dtznn/nonlinear_euler.tdl"), {{"tau", std::to_string(tau)}, {"h", std::to_string(h)}});
      ASSERT_EQ(r.summary.status, RunStatus::completed) << r.summary.message;
      const auto &x = r.log.find("x")->values, &y = r.log.find("y")->values;
      double apart = 0;
      for (size_t k = 0; k < x.size(); ++k) apart = std::max(apart, std::abs(x[k] - y[k]));
      EXPECT_LT(apart, 1e-12) << "h = " << h << ", tau = " << tau;
      residual[i] = 0;
      for (size_t k = 0; k < r.log.times.size(); ++k)
        if (r.log.times[k] >= 7.5) residual[i] = std::max(residual[i], r.log.find("residual")->values[k]);
    }
    EXPECT_NEAR(std::log10(residual[0] / residual[1]), 2, 0.1) << "h = " << h;
    EXPECT_LT(residual[0], 2e-3);
  }
}

}  // namespace
