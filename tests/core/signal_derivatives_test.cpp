// Derivatives with respect to signals: jacobian(F, X) and der(F, hold = X), against closed
// forms and against central differences of the diagram itself (X moved, or t moved with X
// fixed); and the network that znn_design derives from its error function alone, against the
// one written out by hand.
#include "tests/support/diagram_helpers.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <unsupported/Eigen/KroneckerProduct>

#include <cmath>

using namespace terminus;
using namespace terminus::testing;
using ::testing::HasSubstr;

namespace {

// X is the integrator's state, so the diagram can be evaluated at any X and t.
const std::string error_function =
    "A = [2 + sin(t), cos(t); 0.5*t, 3]\n"
    "X = integrator(-X, initial = [1, 0.5; 0.2, 1])\n"
    "E = A*X*X - exp(t)*eye(2) + sin(X)\n";

// The logged signal `name` at (t, x).
Matrix at(CompiledDiagram& c, const std::string& name, double t, const Vector& x) {
  Vector xdot(x.size());
  c.evaluate(t, x.data(), xdot.data());
  for (const auto& l : c.diagram().logs())
    if (l.name == name) return c.signal(l.signal).value();
  throw std::logic_error("not logged: " + name);
}

TEST(Jacobian, IsTheClosedFormAndTheCentralDifferenceOfF) {
  auto c = compile_text(error_function + "J = jacobian(E, X)\nlog E, J, X\n");
  Vector x(4);
  x << 0.7, -0.3, 0.4, 1.1;
  const double t = 0.6;
  const Matrix j = at(*c, "J", t, x);
  // d(A X X + sin X) = A dX X + A X dX + cos(X) .* dX
  const Matrix X = x.reshaped(2, 2), A = (Matrix(2, 2) << 2 + std::sin(t), std::cos(t), 0.5 * t, 3).finished();
  Matrix closed = Eigen::kroneckerProduct(Matrix::Identity(2, 2), A * X).eval() + Eigen::kroneckerProduct(X.transpose(), A).eval();
  closed.diagonal() += X.array().cos().matrix().reshaped();
  EXPECT_LT((j - closed).cwiseAbs().maxCoeff(), 1e-14);
  const double h = 1e-6;
  for (Index k = 0; k < 4; ++k) {
    Vector up = x, down = x;
    up(k) += h;
    down(k) -= h;
    const Vector column = (at(*c, "E", t, up) - at(*c, "E", t, down)).reshaped() / (2 * h);
    EXPECT_LT((column - j.col(k)).cwiseAbs().maxCoeff(), 1e-8) << "column " << k;
  }
}

TEST(Jacobian, OfASignalNotDependingOnXIsZeroAndOfXItselfTheIdentity) {
  auto c = compile_text("X = integrator(-X, initial = [1; 2; 3])\nB = [t; 1]\nZ = jacobian(B, X)\nI = jacobian(X, X)\nlog Z, I\n");
  Vector x(3);
  x << 1, 2, 3;
  EXPECT_EQ(at(*c, "Z", 0.5, x), Matrix::Zero(2, 3));
  EXPECT_EQ(at(*c, "I", 0.5, x), Matrix::Identity(3, 3));
}

TEST(HeldDerivative, IsTheClosedFormAndTheCentralDifferenceInTWithXFixed) {
  auto c = compile_text(error_function + "Et = der(E, hold = X)\nlog E, Et\n");
  Vector x(4);
  x << 0.7, -0.3, 0.4, 1.1;
  const double t = 0.6, h = 1e-5;
  const Matrix et = at(*c, "Et", t, x);
  // dE/dt with X fixed: dA/dt X X - exp(t) I
  const Matrix X = x.reshaped(2, 2), dA = (Matrix(2, 2) << std::cos(t), -std::sin(t), 0.5, 0).finished();
  const Matrix closed = dA * X * X - std::exp(t) * Matrix::Identity(2, 2);
  EXPECT_LT((et - closed).cwiseAbs().maxCoeff(), 1e-14);
  const Matrix difference = (at(*c, "E", t + h, x) - at(*c, "E", t - h, x)) / (2 * h);
  EXPECT_LT((difference - et).cwiseAbs().maxCoeff(), 1e-8);
}

// der(F, hold = X) composes with der(): its own derivative is d2F/dt2 with X held.
TEST(HeldDerivative, ComposesWithDer) {
  auto c = compile_text(error_function + "Et = der(E, hold = X)\nEtt = der(E, 2, hold = X)\nlog Et, Ett, der(Et)\n");
  Vector x(4);
  x << 0.7, -0.3, 0.4, 1.1;
  const double t = 0.6;
  const Matrix X = x.reshaped(2, 2), d2A = (Matrix(2, 2) << -std::sin(t), -std::cos(t), 0, 0).finished();
  const Matrix closed = d2A * X * X - std::exp(t) * Matrix::Identity(2, 2);
  EXPECT_LT((at(*c, "Ett", t, x) - closed).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_LT((at(*c, "der(Et)", t, x) - closed).cwiseAbs().maxCoeff(), 1e-14);
}

TEST(HeldDerivative, OfXItselfIsZero) {
  auto c = compile_text("y = der(t, hold = t)\nz = der(sin(t), 2, hold = sin(t))\nlog y, z\n");
  Vector x;
  EXPECT_EQ(at(*c, "y", 0.3, x)(0), 0.0);
  EXPECT_EQ(at(*c, "z", 0.3, x)(0), 0.0);
}

TEST(HeldDerivative, OfASignalThatDoesNotReadXIsDer) {
  auto c = compile_text("X = integrator(-X, initial = 1)\nB = sin(2*t)\nBt = der(B, hold = X)\nlog Bt\n");
  Vector x(1);
  x << 1;
  EXPECT_NEAR(at(*c, "Bt", 0.3, x)(0), 2 * std::cos(0.6), 1e-15);
}

TEST(SignalDerivatives, BadUsesAreLocatedErrors) {
  EXPECT_THAT(compile_error("X = integrator(-X, initial = 1)\nY = integrator(X, initial = 0)\nF = X + Y\nBt = der(F, hold = der(X))\nlog Bt\n"),
              HasSubstr("test.tdl:4:20: error: hold = der(X): hold a signal, not its derivative"));
  EXPECT_THAT(compile_error("X = integrator(-X, initial = 1)\nF = transfer_fcn(X, num = [1, 1], den = [1, 2])\nJ = jacobian(F, X)\nlog J\n"),
              HasSubstr("between X and F, has state"));
  EXPECT_THAT(compile_error("X = integrator(-X, initial = 1)\nJ = der(X, hold = X, order = 2)\n"), HasSubstr("der takes one named argument, hold"));
  EXPECT_THAT(compile_error("X = integrator(-X, initial = [1; 2])\nF = reshape(X, size(eye(3)))\nlog F\n"),
              HasSubstr("cannot reshape 2 elements into the 3x3 of size(X)"));
}

// Eq. (19)-(21) from E = A X - I alone (examples/znn/inverse.tdl) against the network derived
// by hand (diagrams/inverse_terminal.tdl): the same X(t) at every one of the 10^5 steps.
TEST(ZnnDesign, ThePapersInverseNetworkFromItsErrorFunctionIsTheHandDerivedOne) {
  RunResult design = run_file(source_path("examples/znn/inverse.tdl"));
  RunResult hand = run_file(source_path("diagrams/inverse_terminal.tdl"));
  ASSERT_EQ(design.summary.status, RunStatus::completed) << design.summary.message;
  const LogChannel &a = *design.log.find("X"), &b = *hand.log.find("X");
  ASSERT_EQ(a.samples(), b.samples());
  double worst = 0;
  for (Index i = 0; i < a.samples(); ++i) worst = std::max(worst, (a.sample(i) - b.sample(i)).cwiseAbs().maxCoeff());
  std::printf("max |X_design - X_hand| over %ld samples: %.3g\n", static_cast<long>(a.samples()), worst);
  EXPECT_LE(worst, 1e-14);
  EXPECT_NEAR(block_statistics(*design.compiled, "X/J")["measured_settling_time"],
              block_statistics(*hand.compiled, "X/J")["measured_settling_time"], 1e-12);
}

}  // namespace
