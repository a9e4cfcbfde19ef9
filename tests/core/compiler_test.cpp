// The compiler: connections, shape inference and its errors, evaluation order,
// algebraic loops, constants, and der() expansion.
#include "core/compiled_diagram.hpp"
#include "core/error.hpp"
#include "core/registry.hpp"
#include "tests/support/diagram_helpers.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

using namespace terminus;
using terminus::testing::compile_error;
using terminus::testing::compile_text;
using terminus::testing::evaluate_logged;
using ::testing::HasSubstr;

namespace {

Params scalar(const char* name, double v) { return Params{{name, Matrix::Constant(1, 1, v)}}; }

TEST(Shapes, MismatchNamesBothOperandsShapesAndPlace) {
  std::string err = compile_error("A = [1, 2; 3, 4]\nX = A*A\nE = A*X - eye(3)\nlog E\n");
  EXPECT_THAT(err, HasSubstr("test.tdl:3:9: error: sum 'E': shapes do not match: A*X is 2x2, eye(3) is 3x3"));
  EXPECT_THAT(err, HasSubstr("    E = A*X - eye(3)\n            ^"));
}

TEST(Shapes, InnerDimensionsOfAProduct) {
  std::string err = compile_error("A = ones(2, 3)\nB = ones(2, 2)\nC = A*B\n");
  EXPECT_THAT(err, HasSubstr("test.tdl:3:6: error: mtimes 'C': inner dimensions do not agree for a matrix product: A is 2x3, B is 2x2"));
}

TEST(Shapes, InferredThroughFeedbackFromTheIntegratorsInitialValue) {
  auto c = compile_text("x = integrator(-2*x + ones(3, 1), initial = zeros(3, 1))\ny = x'\n");
  const Diagram& d = c->diagram();
  EXPECT_EQ(c->shape({d.find("y"), 0, 0}), Shape::dense(1, 3));
  EXPECT_EQ(c->state_size(), 3);
}

TEST(Shapes, ScalarInitialValueTakesTheInputShape) {
  auto c = compile_text("x = integrator(ones(2, 3))\n");
  EXPECT_EQ(c->shape({c->diagram().find("x"), 0, 0}), Shape::dense(2, 3));
}

TEST(Shapes, IntegratorInputMustMatchItsState) {
  std::string err = compile_error("x = integrator(ones(2, 2), initial = zeros(3, 1))\n");
  EXPECT_THAT(err, HasSubstr("integrator 'x': the input does not match the integrator's state, which is 3x1: ones(2, 2) is 2x2"));
}

TEST(Connections, UnconnectedInputIsReported) {
  Diagram d;
  d.add("gain", "g", scalar("k", 2.0));
  try {
    compile(std::move(d));
    FAIL() << "expected an error";
  } catch (const DiagramError& e) {
    EXPECT_THAT(e.format(), HasSubstr("input 'u' of gain 'g' is not connected"));
  }
}

TEST(Loops, LoopThroughGainsIsAnAlgebraicLoopListedBlockByBlock) {
  std::string err = compile_error("a = 2*b\nb = 3*c\nc = a + 1\nsimulate algebraic_loops = error\n");
  EXPECT_THAT(err, HasSubstr("error: algebraic loop through 3 blocks"));
  EXPECT_THAT(err, HasSubstr("note: mtimes 'a' at test.tdl:1:6"));
  EXPECT_THAT(err, HasSubstr("note: mtimes 'b' at test.tdl:2:6"));
  EXPECT_THAT(err, HasSubstr("note: sum 'c' at test.tdl:3:7"));
  EXPECT_THAT(err, HasSubstr("solve(M, B)"));
}

// Without algebraic_loops = error the same loop is cut, once, and noted block by block.
TEST(Loops, ALoopOfValuesIsCutOnceWithANoteNamingItsBlocks) {
  auto c = compile_text("a = 2*b\nb = 3*c\nc = a + 1\nlog a\n");
  ASSERT_EQ(c->notes().size(), 1u);
  const std::string note = c->notes()[0].format();
  EXPECT_THAT(note, HasSubstr("note: algebraic loop through 3 blocks, solved as an algebraic constraint on"));
  EXPECT_THAT(note, HasSubstr("mtimes 'a' at test.tdl:1"));
  EXPECT_THAT(note, HasSubstr("mtimes 'b' at test.tdl:2"));
  EXPECT_THAT(note, HasSubstr("sum 'c' at test.tdl:3"));
  EXPECT_EQ(c->algebraic_blocks().size(), 1u);
}

TEST(Loops, LoopThroughAnIntegratorIsNotALoop) {
  EXPECT_EQ(compile_error("x = integrator(-3*x, initial = 1)\n"), "");
}

TEST(Loops, DerivativeThatNeedsItselfIsALoop) {
  // y depends on der(y) at the same instant
  std::string err = compile_error("x = integrator(1, initial = 0)\ny = x + 0.5*der(y)\n");
  EXPECT_THAT(err, HasSubstr("error: algebraic loop"));
}

TEST(Order, EveryNodeComesAfterWhatItReads) {
  // Definitions deliberately written in reverse order of evaluation.
  auto c = compile_text("e = d*2\nd = c + b\nc = sin(b)\nb = a'\na = integrator(ones(2, 1), initial = zeros(2, 1))\n");
  const Diagram& d = c->diagram();
  std::map<int, int> position;
  for (size_t i = 0; i < c->evaluation_order().size(); ++i) position[c->evaluation_order()[i].block] = static_cast<int>(i);
  for (const auto& n : c->evaluation_order()) {
    const DiagramBlock& blk = d.block(n.block);
    for (int u = 0; u < blk.block->input_count(); ++u) {
      int src = blk.inputs[u]->block;
      if (blk.block->feedthrough(u) == Feedthrough::direct && !c->is_constant(src))
        EXPECT_LT(position.at(src), position.at(n.block)) << blk.name << " reads " << d.block(src).name;
    }
  }
  EXPECT_LT(position.at(d.find("a")), position.at(d.find("b")));
  EXPECT_LT(position.at(d.find("d")), position.at(d.find("e")));
}

TEST(Constants, ConstantSubexpressionsAreComputedOnceAtCompileTime) {
  auto c = compile_text("K = 2*eye(2) + ones(2, 2)\ny = K*integrator(ones(2, 1), initial = zeros(2, 1))\n");
  EXPECT_TRUE(c->is_constant(c->diagram().find("K")));
  for (const auto& n : c->evaluation_order()) EXPECT_FALSE(c->is_constant(n.block));
  // the folded value is already there before any evaluation
  Matrix expected = 2 * Matrix::Identity(2, 2) + Matrix::Ones(2, 2);
  EXPECT_EQ(c->signal({c->diagram().find("K"), 0, 0}).value(), expected);
}

TEST(Derivatives, DerOfAConstantIsZeroAndNeedsNoNode) {
  auto c = compile_text("K = [1, 2; 3, 4]\nD = der(K)\nlog D\n");
  EXPECT_TRUE(c->evaluation_order().empty());
  EXPECT_EQ(c->signal(c->diagram().logs()[0].signal).value(), Matrix::Zero(2, 2));
}

// A block without a derivative rule, built in C++ as a user of the API would.
class NoRule final : public Block {
 public:
  NoRule() {
    u_ = declare_input("u");
    y_ = declare_output("y", shape_rules::same_as(u_));
  }
  void output(const Context& c) override { c.out(y_) = c.in(u_); }

 private:
  InputPort u_;
  OutputPort y_;
};

TEST(Derivatives, DerThroughABlockWithoutARuleNamesTheBlock) {
  Diagram d;
  int t = d.add("clock", "t");
  BlockInfo info;
  info.label = "opaque";
  int n = d.add(std::make_unique<NoRule>(), "no_rule", "opaque", info);
  d.connect(d.output(t), d.input(n, "u"));
  d.log("d_opaque", der(d.output(n)));
  try {
    compile(std::move(d));
    FAIL() << "expected an error";
  } catch (const DiagramError& e) {
    EXPECT_THAT(e.format(), HasSubstr("der() needs the derivative of no_rule 'opaque', which has no derivative rule"));
  }
}

TEST(Derivatives, DerOfAnIntegratorOutputIsItsInputExactly) {
  auto c = compile_text("x = integrator(u, initial = [1; 2])\nu = [sin(t); x(1)*x(2)]\nlog der(x), u\n");
  Vector x0, xdot(2);
  c->initial_state(x0);
  c->evaluate(0.7, x0.data(), xdot.data());
  const Diagram& d = c->diagram();
  EXPECT_EQ(c->signal(d.logs()[0].signal).value(), c->signal(d.logs()[1].signal).value());
  EXPECT_DOUBLE_EQ(xdot[0], std::sin(0.7));
  EXPECT_DOUBLE_EQ(xdot[1], 2.0);
}

TEST(Derivatives, SharedSubresultsAreComputedOnce) {
  // der(A) is needed twice; each (block, order) node appears once.
  auto c = compile_text("A = [sin(t), t; t*t, cos(t)]\nB = der(A)*2 + der(A)'\n");
  std::set<std::pair<int, int>> seen;
  for (const auto& n : c->evaluation_order()) EXPECT_TRUE(seen.insert({n.block, n.order}).second);
}

}  // namespace

namespace {

int count_type(const CompiledDiagram& c, const std::string& type) {
  int n = 0;
  for (int b = 0; b < c.diagram().size(); ++b) n += c.diagram().block(b).type == type;
  return n;
}

TEST(Sharing, IdenticalStatelessSubexpressionsBecomeOneBlock) {
  auto c = compile_text("y = sin(3*t) + cos(3*t) - sin(3*t)*2 + der(sin(3*t))\nlog y\n");
  EXPECT_EQ(count_type(*c, "sin"), 1);
  EXPECT_EQ(count_type(*c, "mtimes"), 1);  // 3*t once; the 2 of sin(3*t)*2 is a weight of the sum
  // and the value is still right: sin + cos - 2 sin + 3 cos
  const double t = 0.4;
  EXPECT_NEAR(evaluate_logged("y = sin(3*t) + cos(3*t) - sin(3*t)*2 + der(sin(3*t))\nlog y\n", "y", t)(0),
              -std::sin(3 * t) + 4 * std::cos(3 * t), 1e-15);
}

TEST(Sharing, StatefulBlocksAndNamedDefinitionsAreNeverShared) {
  auto c = compile_text("a = integrator(1, initial = 0)\nb = integrator(1, initial = 0)\nk = 5\nm = 5\ny = a + b + k + m\n");
  EXPECT_EQ(count_type(*c, "integrator"), 2);
  EXPECT_GE(c->diagram().find("k"), 0);
  EXPECT_GE(c->diagram().find("m"), 0);
}

// Minor steps compute only what dx/dt needs, and reuse the sub-graph of t alone at a repeated t.
TEST(MinorSteps, SkipOutputOnlyNodesAndReuseTimeOnlyNodes) {
  const std::string text =
      "A = [sin(3*t), cos(3*t); -cos(3*t), sin(3*t)]\n"
      "X = integrator(A \\ (-der(A)*X - 5*(A*X - eye(2))), initial = zeros(2, 2))\n"
      "X_true = A'\nJ = norm(A*X - eye(2))\nlog X_true, J\n";
  auto c = compile_text(text);
  // The t-only part: t, 3*t, sin, cos, -cos, A, their first derivatives, and -der(A).
  EXPECT_EQ(c->time_only_node_count(), 13);
  EXPECT_LT(c->derivative_node_count(), static_cast<int>(c->evaluation_order().size()));
  auto reference = compile_text(text);

  Vector x0, x1(4), xdot(4), expected(4);
  c->initial_state(x0);
  x1 << 0.3, -0.2, 0.5, 0.1;
  c->evaluate(0.4, x0.data(), xdot.data());
  c->evaluate_derivatives(0.4, x1.data(), xdot.data());  // t repeats: A(t) is reused, X is new
  reference->evaluate(0.4, x1.data(), expected.data());
  EXPECT_EQ(xdot, expected);

  // Output-only nodes are left alone until complete_outputs().
  const Diagram& d = c->diagram();
  const Signal& x_true = c->signal(d.logs()[0].signal);
  c->evaluate_derivatives(1.1, x1.data(), xdot.data());
  EXPECT_DOUBLE_EQ(x_true.value()(0, 0), std::sin(3 * 0.4));
  c->complete_outputs();
  EXPECT_DOUBLE_EQ(x_true.value()(0, 0), std::sin(3 * 1.1));
  EXPECT_DOUBLE_EQ(x_true.value()(1, 0), std::cos(3 * 1.1));
  reference->evaluate(1.1, x1.data(), expected.data());
  EXPECT_EQ(xdot, expected);
  EXPECT_DOUBLE_EQ(c->signal(d.logs()[1].signal).value()(0, 0), reference->signal(reference->diagram().logs()[1].signal).value()(0, 0));
}

}  // namespace
