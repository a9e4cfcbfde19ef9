// Sources: clock, constants, step, ramp, noise, and the sparse generators and Matrix
// Market reader against independently built matrices.
#include "tests/support/cli.hpp"
#include "tests/support/block_harness.hpp"
#include "tests/support/derivative_samples.hpp"
#include "tests/support/diagram_helpers.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

using namespace terminus;
using namespace terminus::testing;
using ::testing::HasSubstr;

namespace {

// Samples for the derivative-rule check (tests/support/derivative_samples.hpp).
TERMINUS_DERIVATIVE_SAMPLES(
    {"clock", "y = clock()"},
    {"constant", "y = constant(value = [1, 2; 3, 4]) + 0*t"},
    {"speye", "y = (2 + sin(t))*speye(3) + t*laplacian1d(3)"},
    {"laplacian1d", "y = t^2*laplacian1d(4) + speye(4)"},
    {"laplacian2d", "y = sin(t)*laplacian2d(2, 3) + (t*speye(6))'"},
    {"tridiag", "y = [cos(t)*tridiag(3, 1, 4, 2), speye(3); speye(3), t*speye(3)]"},
    {"spdiags", "y = spdiags(w.*w + [t; 0]) + laplacian1d(2)"},
    {"mmread", "y = t*mmread(file = \"" + std::string(TERMINUS_SOURCE_DIR) + "/tests/blocks/data/small.mtx\")"},
    {"step", "y = step(time = 5, before = 1, after = 2) * U"},
    {"ramp", "y = ramp(slope = 2, start = 0.1) * U"},
    {"noise", "y = noise(rows = 2, cols = 1, sigma = 1, bandwidth = 5, seed = 7)"});

TEST(Ramp, AloneIsItsLawInTime) {
  BlockHarness h("ramp", {{"slope", Matrix::Constant(1, 1, 2.0)}, {"start", Matrix::Constant(1, 1, 1.0)}, {"initial", Matrix::Constant(1, 1, 0.5)}});
  EXPECT_EQ(h.time(0.5).output()(0), 0.5);
  EXPECT_EQ(h.time(3.0).output()(0), 0.5 + 2 * 2.0);
  EXPECT_EQ(h.output("y", 1)(0), 2.0);
}

TEST(Clock, IsTheTime) { EXPECT_EQ(evaluate_logged("y = t\nlog y\n", "y", 3.25)(0), 3.25); }

TEST(Step, SwitchesAtItsTime) {
  const std::string text = "y = step(time = 2, before = [1, 2], after = [3, 4])\nlog y\n";
  EXPECT_EQ(evaluate_logged(text, "y", 1.999), (Matrix(1, 2) << 1, 2).finished());
  EXPECT_EQ(evaluate_logged(text, "y", 2.0), (Matrix(1, 2) << 3, 4).finished());
}

TEST(Ramp, StartsAtItsTime) {
  const std::string text = "y = ramp(slope = 2, start = 1, initial = 5)\nlog y\n";
  EXPECT_EQ(evaluate_logged(text, "y", 0.5)(0), 5);
  EXPECT_EQ(evaluate_logged(text, "y", 3.0)(0), 9);
}

TEST(Noise, IsReproducibleFromItsSeedAndHasTheRequestedVariance) {
  auto run = [](int seed) {
    return run_text("y = noise(rows = 1, cols = 1, sigma = 0.5, bandwidth = 20, seed = " + std::to_string(seed) +
                    ")\nlog y\nsimulate stop = 2000, solver = ode1, step = 0.05\n");
  };
  auto a = run(3), b = run(3), c = run(4);
  EXPECT_EQ(a.log.channels[0].values, b.log.channels[0].values);
  EXPECT_NE(a.log.channels[0].values, c.log.channels[0].values);
  const auto& v = a.log.channels[0].values;
  double mean = 0, square = 0;
  for (double x : v) {
    mean += x;
    square += x * x;
  }
  mean /= v.size();
  square /= v.size();
  EXPECT_NEAR(mean, 0.0, 0.05);
  EXPECT_NEAR(square - mean * mean, 0.25, 0.05);  // sigma^2, within sampling error
}

TEST(SparseSources, Laplacian2dIsTheFivePointStencil) {
  Matrix l = evaluate_logged("L = laplacian2d(3, 2)\nlog L\n", "L");
  // grid points k = j*3 + i; neighbours differ by 1 within a row, by 3 across rows
  for (int k = 0; k < 6; ++k)
    for (int m = 0; m < 6; ++m) {
      const int ik = k % 3, jk = k / 3, im = m % 3, jm = m / 3;
      const int distance = std::abs(ik - im) + std::abs(jk - jm);
      EXPECT_EQ(l(k, m), k == m ? 4.0 : distance == 1 ? -1.0 : 0.0) << k << "," << m;
    }
}

TEST(SparseSources, TridiagSpeyeLaplacian1d) {
  Matrix t = evaluate_logged("T = tridiag(3, 1, 5, 2)\nlog T\n", "T");
  EXPECT_EQ(t, (Matrix(3, 3) << 5, 2, 0, 1, 5, 2, 0, 1, 5).finished());
  EXPECT_EQ(evaluate_logged("I = speye(3)\nlog I\n", "I"), Matrix::Identity(3, 3));
  EXPECT_EQ(evaluate_logged("L = laplacian1d(3)\nlog L\n", "L"), (Matrix(3, 3) << 2, -1, 0, -1, 2, -1, 0, -1, 2).finished());
}

// spdiags(v): diag(v) sparse, with every diagonal entry stored (a zero of v too), and a
// solve with it against the dense diag's.
TEST(SparseSources, SpdiagsIsTheDiagonalOfItsVectorStoredSparse) {
  const double t = 0.7;
  const Matrix d = evaluate_logged("D = spdiags([1 + t; 0; sin(t)])\nlog D\n", "D", t);
  EXPECT_EQ(d, Matrix(Vector((Vector(3) << 1 + t, 0, std::sin(t)).finished()).asDiagonal()));
  auto c = compile_text("D = spdiags([1 + t; 0; sin(t)])\nlog D\n");
  EXPECT_TRUE(c->shape(c->diagram().logs()[0].signal).sparse);
  EXPECT_EQ(c->signal(c->diagram().logs()[0].signal).sparse.nonZeros(), 3);
  const Matrix x = evaluate_logged("x = (spdiags([2 + t; 3; 4]) + laplacian1d(3)) \\ [1; 2; 3]\nlog x\n", "x", t);
  Matrix m(3, 3);
  m << 4 + t, -1, 0, -1, 5, -1, 0, -1, 6;
  EXPECT_LT((x - m.partialPivLu().solve(Vector((Vector(3) << 1, 2, 3).finished()))).norm(), 1e-14);
  EXPECT_THAT(compile_error("D = spdiags([1, 2])\nlog D\n"), ::testing::HasSubstr("spdiags takes a dense column vector"));
}

TEST(SparseSources, MatrixMarketGeneralAndSymmetricRelativeToTheDiagram) {
  auto dir = scratch_directory("mmread");
  write_file(dir / "general.mtx", "%%MatrixMarket matrix coordinate real general\n% comment\n2 3 3\n1 1 1.5\n2 3 -2\n1 2 4e-1\n");
  write_file(dir / "symmetric.mtx", "%%MatrixMarket matrix coordinate integer symmetric\n2 2 2\n1 1 3\n2 1 7\n");
  auto diagram = write_file(dir / "m.tdl", "G = mmread(\"general.mtx\")\nS = mmread(file = \"symmetric.mtx\")\nlog G, S\n");
  auto c = compile(language::load_diagram_file(diagram).diagram);
  Vector x, xdot;
  c->initial_state(x);
  c->evaluate(0, x.data(), xdot.data());
  EXPECT_EQ(c->signal(c->diagram().logs()[0].signal).to_dense(), (Matrix(2, 3) << 1.5, 0.4, 0, 0, 0, -2).finished());
  EXPECT_EQ(c->signal(c->diagram().logs()[1].signal).to_dense(), (Matrix(2, 2) << 3, 7, 7, 0).finished());
  EXPECT_TRUE(c->signal(c->diagram().logs()[0].signal).shape.sparse);
}

TEST(SparseSources, MalformedMatrixMarketFilesAreLocatedErrors) {
  auto dir = scratch_directory("mmread-bad");
  write_file(dir / "bad.mtx", "%%MatrixMarket matrix coordinate real general\n2 2 3\n1 1 1\n3 1 2\n");
  auto diagram = write_file(dir / "m.tdl", "G = mmread(\"bad.mtx\")\nH = mmread(\"missing.mtx\")\n");
  try {
    language::load_diagram_file(diagram);
    FAIL();
  } catch (const DiagramError& e) {
    EXPECT_THAT(e.format(), HasSubstr("m.tdl:1:5: error: mmread 'G': mmread \"" + (dir / "bad.mtx").string() + "\": entry 2 is out of range"));
    EXPECT_THAT(e.format(), HasSubstr("m.tdl:2:5: error: mmread 'H'"));
    EXPECT_THAT(e.format(), HasSubstr("cannot be opened"));
  }
}

}  // namespace
