// Section 4 of the paper, from diagrams/puma560_rmp*.tdl: the PUMA560 tracks the triangle
// and its joints return to the desired angles. Positions are checked with the test's own
// closed-form kinematics, from the logged joint angles.
#include "tests/support/diagram_helpers.hpp"
#include "tests/support/puma560_reference.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace terminus;
using namespace terminus::testing;

namespace {

const Vector theta_star = (Vector(6) << 0, -M_PI / 4, 0, M_PI / 2, -M_PI / 4, 0).finished();

// The desired path, written here from its description: an equilateral triangle of side
// 0.4 m starting at f(theta_star), vertices r0, r0 + (0, -0.4, 0), r0 + (0, -0.2, 0.2 sqrt 3),
// one side per 2 s with s = L sin^2(pi tau / 4).
Eigen::Vector3d desired(double t) {
  const Eigen::Vector3d r0 = puma560_position(theta_star);
  const Eigen::Vector3d v[3] = {r0, r0 + Eigen::Vector3d(0, -0.4, 0), r0 + Eigen::Vector3d(0, -0.2, 0.2 * std::sqrt(3.0))};
  const int side = std::min(2, static_cast<int>(t / 2));
  const double tau = t - 2 * side;
  const double s = std::pow(std::sin(M_PI * tau / 4), 2);
  return v[side] + s * (v[(side + 1) % 3] - v[side]);
}

struct Planning {
  RunResult run;
  Vector deviation;       // theta(6) - theta_star
  double position_error;  // max over t >= from and axes of |r*(t) - f(theta(t))|
};

Planning plan(const std::string& file, std::vector<std::pair<std::string, std::string>> overrides, double from = 2.0) {
  Planning p;
  p.run = run_file(source_path("diagrams/" + file), std::move(overrides));
  const LogChannel& theta = *p.run.log.find("theta");
  p.deviation = theta.sample(theta.samples() - 1) - theta_star;
  p.position_error = 0;
  for (Index i = 0; i < theta.samples(); i += 10)
    if (p.run.log.times[i] >= from)
      p.position_error =
          std::max(p.position_error, (desired(p.run.log.times[i]) - puma560_position(theta.sample(i))).cwiseAbs().maxCoeff());
  return p;
}

TEST(Puma560Planning, ExactTerminalNetworkReturnsTheJointsTenTimesBetterThanThePaper) {
  Planning p = plan("puma560_rmp.tdl", {});
  ASSERT_EQ(p.run.summary.status, RunStatus::completed) << p.run.summary.message;
  std::printf("terminal, exact: theta(6) - theta*(0) = [%.3g %.3g %.3g %.3g %.3g %.3g], max position error for t >= 2 s: %.3g m\n",
              p.deviation(0), p.deviation(1), p.deviation(2), p.deviation(3), p.deviation(4), p.deviation(5), p.position_error);
  EXPECT_LE(p.deviation.cwiseAbs().maxCoeff(), 3.4e-6);
  EXPECT_EQ(p.deviation(5), 0.0);  // joint 6 does not move the tool position: it never moves
  EXPECT_LE(p.position_error, 1e-7);
  // the start is off the path; the network brings the tool onto it
  EXPECT_GT((desired(0) - puma560_position(p.run.log.find("theta")->sample(0))).norm(), 0.01);
}

TEST(Puma560Planning, ExactAsymptoticNetworksReturnTheJointsAsWell) {
  // Their joints return as well. Their position error is larger: the start-up error decays
  // only as exp(-rho t), and where a joint crosses its desired angle, z = kappa_s S(theta -
  // theta*) has an infinite slope that the network follows with a lag it removes at rate
  // rho, where the terminal network removes it in finite time. Measured: about 4e-7 m
  // from t = 4 s on, against 5e-9 m for the terminal network.
  for (int rho : {5, 8, 10}) {
    Planning p = plan("puma560_rmp_asymptotic.tdl", {{"rho", std::to_string(rho)}}, 4.0);
    ASSERT_EQ(p.run.summary.status, RunStatus::completed) << p.run.summary.message;
    std::printf("asymptotic rho = %d, exact: max |theta(6) - theta*(0)| = %.3g, position error for t >= 4 s %.3g m\n", rho,
                p.deviation.cwiseAbs().maxCoeff(), p.position_error);
    EXPECT_LE(p.deviation.cwiseAbs().maxCoeff(), 3.4e-6) << rho;
    EXPECT_LE(p.position_error, 1e-6) << rho;
  }
}

TEST(Puma560Planning, WithoutTheDwTermThePapersTable1IsReproduced) {
  const double paper[] = {1.2e-3, 5.7e-4, 3.6e-4};  // Table 1: worst deviation for rho = 5, 8, 10
  std::vector<double> worst;
  for (int k = 0; k < 3; ++k) {
    const int rho = k == 0 ? 5 : k == 1 ? 8 : 10;
    Planning p = plan("puma560_rmp_asymptotic.tdl", {{"rho", std::to_string(rho)}, {"with_dM", "0"}});
    ASSERT_EQ(p.run.summary.status, RunStatus::completed) << p.run.summary.message;
    worst.push_back(p.deviation.cwiseAbs().maxCoeff());
    std::printf("asymptotic rho = %d, without dW/dt Y: max |theta(6) - theta*(0)| = %.3g (paper %.2g)\n", rho, worst.back(), paper[k]);
    EXPECT_LT(worst.back(), 2 * paper[k]);
    EXPECT_GT(worst.back(), paper[k] / 2);
  }
  Planning terminal = plan("puma560_rmp.tdl", {{"with_dM", "0"}});
  const double terminal_worst = terminal.deviation.cwiseAbs().maxCoeff();
  std::printf("terminal, without dW/dt Y: max |theta(6) - theta*(0)| = %.3g (paper 3.4e-5)\n", terminal_worst);
  EXPECT_GT(worst[0], worst[1]);
  EXPECT_GT(worst[1], worst[2]);
  EXPECT_GT(worst[2], terminal_worst);
}

}  // namespace
