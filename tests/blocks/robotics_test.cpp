// Robotics blocks: the PUMA560 kinematics (KDL) against a closed-form DH product written
// here, its Jacobian and Jacobian derivative against central differences, and the path.
#include "tests/support/block_harness.hpp"
#include "tests/support/derivative_samples.hpp"
#include "tests/support/diagram_helpers.hpp"
#include "tests/support/puma560_reference.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

using namespace terminus;
using namespace terminus::testing;

namespace {

// Samples for the derivative-rule check (tests/support/derivative_samples.hpp).
TERMINUS_DERIVATIVE_SAMPLES(
    {"puma560", "q = [0.3*sin(t); -0.7 + 0.2*t; 0.1; 1.5 - 0.3*cos(2*t); -0.6; t]\nK = puma560(q, d3 = 0.15)\ny = [K.f, K.J]"},
    {"serial_chain", "q = [sin(t); cos(t); t]\nK = serial_chain(q, a = [0.5, 0.3, 0.2], alpha = [pi/2, 0, 0], d = [0.1, 0, 0.05])\ny = [K.f, K.J]"},
    {"polygon_path", "y = polygon_path(vertices = [0, 1, 1; 0, 0, 2], period = 3)"});

// The puma560 block alone at q with joint rates dq: der(J) is Jdot(q, dq), der(f) = J dq.
Matrix kinematics_at(const Vector& q, const Vector& dq, const char* what) {
  BlockHarness h("puma560", {{"d3", Matrix::Constant(1, 1, 0.15)}});
  h.input("q", q, {dq});
  const std::string name = what;
  if (name == "f") return h.output("f");
  if (name == "J") return h.output("J");
  if (name == "Jdot") return h.output("J", 1);
  return h.output("f", 1);
}

const std::vector<Vector> poses = {
    (Vector(6) << 0, -M_PI / 4, 0, M_PI / 2, -M_PI / 4, 0).finished(),
    (Vector(6) << 0, -0.9, 0, 1.5, -0.7, 0).finished(),
    (Vector(6) << 0.4, 0.3, -0.8, 0.2, 1.1, -2.0).finished(),
};
const Vector rates = (Vector(6) << 0.3, -0.5, 0.7, 1.1, -0.2, 0.9).finished();

TEST(Puma560, PositionMatchesTheClosedFormDhProduct) {
  for (const Vector& q : poses) {
    Matrix f = kinematics_at(q, rates, "f");
    EXPECT_LT((f - puma560_position(q, 0.15)).norm(), 1e-14) << q.transpose();
  }
}

TEST(Puma560, JacobianAndItsDerivativeMatchCentralDifferences) {
  const double h = 1e-5;
  for (const Vector& q : poses) {
    Matrix j = kinematics_at(q, rates, "J");
    Matrix fd(3, 6), jdot_fd(3, 6);
    for (int k = 0; k < 6; ++k) {
      Vector e = Vector::Zero(6);
      e(k) = h;
      fd.col(k) = (puma560_position(q + e, 0.15) - puma560_position(q - e, 0.15)) / (2 * h);
    }
    EXPECT_LT((j - fd).norm(), 1e-9) << q.transpose();
    EXPECT_EQ(j.col(5).norm(), 0.0);  // joint 6 turns about the tool axis
    // Jdot(q, dq) = d/ds J(q + s dq) at s = 0, differenced on the closed-form Jacobian
    Matrix jdot = kinematics_at(q, rates, "Jdot");
    const double s = 1e-3;  // 4th-order difference along dq
    jdot_fd = (-puma560_jacobian(q + 2 * s * rates, 0.15) + 8 * puma560_jacobian(q + s * rates, 0.15) -
               8 * puma560_jacobian(q - s * rates, 0.15) + puma560_jacobian(q - 2 * s * rates, 0.15)) / (12 * s);
    EXPECT_LT((jdot - jdot_fd).norm(), 1e-8) << q.transpose();
    EXPECT_LT((kinematics_at(q, rates, "v") - j * rates).norm(), 1e-14);
  }
}

TEST(PolygonPath, VisitsTheVerticesWithZeroVelocity) {
  const std::string path = "r = polygon_path(vertices = [0, 1, 1; 0, 0, 2], period = 3)\nlog r, der(r)\n";
  for (auto [t, x, y] : std::vector<std::tuple<double, double, double>>{{0, 0, 0}, {1, 1, 0}, {2, 1, 2}, {3, 0, 0}, {4, 1, 0}}) {
    Matrix r = evaluate_logged(path, "r", t);
    EXPECT_NEAR(r(0), x, 1e-15) << t;
    EXPECT_NEAR(r(1), y, 1e-15) << t;
    EXPECT_LT(evaluate_logged(path, "der(r)", t).norm(), 1e-14) << t;
  }
  // halfway along the first side: s = L sin^2(pi/4) = L/2, speed L pi / (2 T_side)
  EXPECT_NEAR(evaluate_logged(path, "r", 0.5)(0), 0.5, 1e-15);
  EXPECT_NEAR(evaluate_logged(path, "der(r)", 0.5)(0), M_PI / 2, 1e-14);
}

}  // namespace
