// PUMA560 position kinematics in closed form, written for the tests independently of
// the engine and of KDL: the product of standard DH link transforms
//   A_i = RotZ(q_i) TransZ(d_i) TransX(a_i) RotX(alpha_i)
// with the table of the paper, section 4 (alpha = [pi/2, 0, -pi/2, pi/2, -pi/2, 0],
// a2 = 0.4318, a3 = 0.0203, d4 = 0.4318, d6 = 0.25625, d3 a parameter).
#pragma once

#include <Eigen/Dense>

#include <cmath>

namespace terminus::testing {

inline Eigen::Vector3d puma560_position(const Eigen::VectorXd& q, double d3 = 0.0) {
  const double alpha[6] = {M_PI / 2, 0, -M_PI / 2, M_PI / 2, -M_PI / 2, 0};
  const double a[6] = {0, 0.4318, 0.0203, 0, 0, 0};
  const double d[6] = {0, 0, d3, 0.4318, 0, 0.25625};
  Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
  for (int i = 0; i < 6; ++i) {
    const double ct = std::cos(q(i)), st = std::sin(q(i)), ca = std::cos(alpha[i]), sa = std::sin(alpha[i]);
    Eigen::Matrix4d link;
    link << ct, -st * ca, st * sa, a[i] * ct,
            st, ct * ca, -ct * sa, a[i] * st,
            0, sa, ca, d[i],
            0, 0, 0, 1;
    t = t * link;
  }
  return t.block<3, 1>(0, 3);
}

// The position Jacobian by 8th-order central differences of the closed form.
inline Eigen::MatrixXd puma560_jacobian(const Eigen::VectorXd& q, double d3 = 0.0) {
  const double h = 1e-3;
  const double w[4] = {4.0 / 5, -1.0 / 5, 4.0 / 105, -1.0 / 280};
  Eigen::MatrixXd j(3, 6);
  for (int k = 0; k < 6; ++k) {
    Eigen::Vector3d col = Eigen::Vector3d::Zero();
    for (int m = 1; m <= 4; ++m) {
      Eigen::VectorXd e = Eigen::VectorXd::Zero(6);
      e(k) = m * h;
      col += w[m - 1] * (puma560_position(q + e, d3) - puma560_position(q - e, d3)) / h;
    }
    j.col(k) = col;
  }
  return j;
}

}  // namespace terminus::testing
