// The diagram language: every construct's meaning, checked by value, and the
// front end's scoping, overrides, files and error reporting.
#include "core/language/front_end.hpp"
#include "tests/support/cli.hpp"
#include "tests/support/diagram_helpers.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>

using namespace terminus;
using namespace terminus::testing;
using ::testing::HasSubstr;

namespace {

Matrix value_at(const std::string& text, const std::string& name, double t = 0.7, const language::LoadOptions& o = {}) {
  return evaluate_logged(text, name, t, o);
}

const double t0 = 0.7;
Matrix M_at(double t) {
  Matrix m(2, 2);
  m << 2 + std::sin(t), 1, 1, 2 + std::cos(t);
  return m;
}

const std::string matrices = "M = [2 + sin(t), 1; 1, 2 + cos(t)]\nb = [1; t]\n";

TEST(Language, SolveAndRightSolveMatchEigen) {
  Matrix x = value_at(matrices + "x = M \\ b\nlog x\n", "x");
  Vector b(2);
  b << 1, t0;
  EXPECT_LT((x - M_at(t0).lu().solve(b)).norm(), 1e-14);
  Matrix r = value_at(matrices + "r = b' / M\nlog r\n", "r");
  EXPECT_LT((r * M_at(t0) - b.transpose()).norm(), 1e-14);
  Matrix h = value_at(matrices + "h = b / 2\nlog h\n", "h");
  EXPECT_DOUBLE_EQ(h(1), t0 / 2);
}

TEST(Language, ArithmeticOperators) {
  Matrix m = M_at(t0);
  EXPECT_LT((value_at(matrices + "p = M^3\nlog p\n", "p") - m * m * m).norm(), 1e-12);
  EXPECT_LT((value_at(matrices + "p = M .* M - M ./ M\nlog p\n", "p") - (m.cwiseProduct(m) - Matrix::Ones(2, 2))).norm(), 1e-14);
  EXPECT_LT((value_at(matrices + "p = M .^ 3\nlog p\n", "p") - m.array().cube().matrix()).norm(), 1e-12);
  EXPECT_LT((value_at(matrices + "p = -M' + 2*M - M*2 + 1\nlog p\n", "p") - (-m.transpose() + Matrix::Ones(2, 2))).norm(), 1e-14);
  // precedence as in MATLAB: -a^2 = -(a^2), 2^-1 = 0.5, 1 - 2 - 3 = -4
  EXPECT_DOUBLE_EQ(value_at("p = -3^2\nlog p\n", "p")(0), -9);
  EXPECT_DOUBLE_EQ(value_at("p = 2^-1\nlog p\n", "p")(0), 0.5);
  EXPECT_DOUBLE_EQ(value_at("p = 1 - 2 - 3\nlog p\n", "p")(0), -4);
  EXPECT_DOUBLE_EQ(value_at("p = 2*3 + 4/2\nlog p\n", "p")(0), 8);
}

// a - k*b with k a number or a scalar parameter is one sum block with weights: no product.
TEST(Language, ConstantScalarFactorsOfSumTermsBecomeWeights) {
  const std::string text = "param k = 3\nA = [sin(t), 1; t, 2]\ny = A - k*A' + 2.5*t - A*0.5 + t*A\nlog y, der(y)\n";
  auto count = [](const CompiledDiagram& c, const std::string& type) {
    int n = 0;
    for (int b = 0; b < c.diagram().size(); ++b) n += c.diagram().block(b).type == type;
    return n;
  };
  EXPECT_EQ(count(*compile_text(text), "mtimes"), 1);  // only t*A, whose factor is not a constant
  auto expected = [](double t, double k) {
    Matrix a(2, 2), da(2, 2);
    a << std::sin(t), 1, t, 2;
    da << std::cos(t), 0, 1, 0;
    Matrix y = a - k * a.transpose() - 0.5 * a + t * a;
    y.array() += 2.5 * t;
    Matrix dy = da - k * da.transpose() - 0.5 * da + a + t * da;
    dy.array() += 2.5;
    return std::make_pair(y, dy);
  };
  EXPECT_LT((value_at(text, "y") - expected(t0, 3).first).norm(), 1e-14);
  EXPECT_LT((value_at(text, "der(y)") - expected(t0, 3).second).norm(), 1e-14);
  language::LoadOptions o;
  o.overrides = {{"k", "-7"}};
  EXPECT_LT((value_at(text, "y", t0, o) - expected(t0, -7).first).norm(), 1e-14);
}

TEST(Language, MatricesConcatenationAndSpaces) {
  Matrix a = value_at("A = [1 2; 3 4]\nlog A\n", "A");
  EXPECT_EQ(a, (Matrix(2, 2) << 1, 2, 3, 4).finished());
  Matrix b = value_at("B = [1 -2]\nC = [1 - 2]\nlog B, C\n", "B");
  EXPECT_EQ(b, (Matrix(1, 2) << 1, -2).finished());
  EXPECT_EQ(value_at("C = [1 - 2]\nlog C\n", "C")(0), -1);
  Matrix blocks = value_at("A = [eye(2), ones(2, 1); zeros(1, 2), 5]\nlog A\n", "A");
  Matrix expected(3, 3);
  expected << 1, 0, 1, 0, 1, 1, 0, 0, 5;
  EXPECT_EQ(blocks, expected);
  Matrix rows = value_at("A = [1, 2\n3, 4]\nlog A\n", "A");  // a newline separates rows
  EXPECT_EQ(rows, (Matrix(2, 2) << 1, 2, 3, 4).finished());
}

TEST(Language, IndexingIsOneBased) {
  const std::string A = "A = [1, 2, 3; 4, 5, 6]\nv = [10; 20; 30; 40]\n";
  EXPECT_EQ(value_at(A + "y = A(2, 3)\nlog y\n", "y")(0), 6);
  EXPECT_EQ(value_at(A + "y = A(:, 2)\nlog y\n", "y"), (Matrix(2, 1) << 2, 5).finished());
  EXPECT_EQ(value_at(A + "y = A(2, :)\nlog y\n", "y"), (Matrix(1, 3) << 4, 5, 6).finished());
  EXPECT_EQ(value_at(A + "y = v(2:3)\nlog y\n", "y"), (Matrix(2, 1) << 20, 30).finished());
  EXPECT_EQ(value_at(A + "y = v(4:-2:1)\nlog y\n", "y"), (Matrix(2, 1) << 40, 20).finished());
  EXPECT_EQ(value_at(A + "y = A(:)\nlog y\n", "y"), (Matrix(6, 1) << 1, 4, 2, 5, 3, 6).finished());
}

// A parameter is indexed as a signal is (POLLU's 25 rate constants as one vector k).
TEST(Language, ParametersAreIndexedLikeSignals) {
  const std::string k = "param k = [2, 3, 5; 7, 11, 13]\n";
  EXPECT_EQ(value_at(k + "y = k(2, 3)*t\nlog y\n", "y", 0.5)(0), 6.5);
  EXPECT_EQ(value_at(k + "y = k(2, :)\nlog y\n", "y"), (Matrix(1, 3) << 7, 11, 13).finished());
  EXPECT_EQ(value_at(k + "y = k(5)\nlog y\n", "y")(0), 5);
}

TEST(Language, ElementwiseFunctionsNormsAndConstants) {
  EXPECT_DOUBLE_EQ(value_at("y = exp(t) + log(t) + sqrt(t) + atan(t)\nlog y\n", "y")(0),
                   std::exp(t0) + std::log(t0) + std::sqrt(t0) + std::atan(t0));
  EXPECT_DOUBLE_EQ(value_at("v = [3; -4]\nn = norm(v)\nlog n\n", "n")(0), 5);
  EXPECT_DOUBLE_EQ(value_at("v = [3; -4]\nn = norm(v, inf)\nlog n\n", "n")(0), 4);
  EXPECT_DOUBLE_EQ(value_at("v = [3; -4]\nn = norm(v, 2)\nlog n\n", "n")(0), 5);
  EXPECT_DOUBLE_EQ(value_at("y = pi\nlog y\n", "y")(0), M_PI);
  EXPECT_EQ(value_at("y = eye(2, 3)\nlog y\n", "y"), Matrix::Identity(2, 3));
  EXPECT_DOUBLE_EQ(value_at("y = t\nlog y\n", "y", 2.5)(0), 2.5);
}

TEST(Language, DerIsExactForTimeFunctions) {
  const double t = 0.3;
  Matrix d = value_at("A = [sin(3*t), cos(3*t); -cos(3*t), sin(3*t)]\nD = der(A)\nlog D\n", "D", t);
  Matrix expected(2, 2);
  expected << 3 * std::cos(3 * t), -3 * std::sin(3 * t), 3 * std::sin(3 * t), 3 * std::cos(3 * t);
  EXPECT_LT((d - expected).norm(), 1e-15);
  EXPECT_DOUBLE_EQ(value_at("y = der(t^3, 2)\nlog y\n", "y", t)(0), 6 * t);
  EXPECT_DOUBLE_EQ(value_at("y = der(der(sin(t)))\nlog y\n", "y", t)(0), -std::sin(t));
}

TEST(Language, PositionalArgumentsAfterTheInputsAreParametersInOrder) {
  // terminal(e, 0.3) = terminal(e, delta = 0.3) = sqrt(|e| / (|e| + 1/0.3)) sgn(e)
  Matrix y = value_at("e = [2; -0.5]\ny = terminal(e, 0.3)\nlog y\n", "y");
  EXPECT_DOUBLE_EQ(y(0), std::sqrt(2 / (2 + 1 / 0.3)));
  EXPECT_DOUBLE_EQ(y(1), -std::sqrt(0.5 / (0.5 + 1 / 0.3)));
  EXPECT_EQ(value_at("g = gain(t, 3)\nlog g\n", "g")(0), 3 * t0);
  EXPECT_THAT(compile_error("e = [2; -0.5]\ny = terminal(e, 0.3, 1e-6, 4)\n"),
              HasSubstr("test.tdl:2:28: error: 'terminal' takes 1 input and 2 parameters; this argument is one too many"));
}

TEST(Language, OrderOfDefinitionsDoesNotMatter) {
  const std::string forward = "x = integrator(u, initial = [1; 0])\nu = [x(2); -k*x(1)]\nk = 4\nlog x\nsimulate stop = 2, solver = ode4, step = 0.01\n";
  const std::string backward = "simulate stop = 2, solver = ode4, step = 0.01\nlog x\nk = 4\nu = [x(2); -k*x(1)]\nx = integrator(u, initial = [1; 0])\n";
  auto a = run_text(forward), b = run_text(backward);
  ASSERT_EQ(a.log.times.size(), b.log.times.size());
  EXPECT_EQ(a.log.find("x")->values, b.log.find("x")->values);
  EXPECT_NEAR(a.log.find("x")->values[2 * 200], std::cos(2 * 2.0), 1e-7);  // x1 = cos(2t)
}

TEST(Language, ParametersAndOverrides) {
  const std::string text = "param rate = 2\nparam X0 = [1; 2]\ny = rate*X0\nlog y\n";
  EXPECT_EQ(value_at(text, "y"), (Matrix(2, 1) << 2, 4).finished());
  language::LoadOptions o;
  o.overrides = {{"rate", "3"}, {"X0", "[1; 1] * 5"}};
  EXPECT_EQ(value_at(text, "y", 0, o), (Matrix(2, 1) << 15, 15).finished());
  auto loaded = language::load_diagram_text("test.tdl", text, o);
  EXPECT_EQ(std::get<Matrix>(loaded.params.at("rate"))(0), 3);
  // parameters may use each other in any order; strings are parameters too
  EXPECT_DOUBLE_EQ(value_at("param b = 2*a\nparam a = 3\nparam kind = \"inf\"\ny = norm([b; 1], kind)\nlog y\n", "y")(0), 6);
  language::LoadOptions bad;
  bad.overrides = {{"rat", "3"}};
  try {
    language::load_diagram_text("test.tdl", text, bad);
    FAIL();
  } catch (const DiagramError& e) {
    EXPECT_THAT(e.format(), HasSubstr("--set rat: the diagram has no parameter 'rat'; did you mean 'rate'?"));
  }
}

TEST(Language, SettingsFromTheFile) {
  auto loaded = language::load_diagram_text("test.tdl",
                                            "x = t\nsimulate start = 1, stop = 3, solver = ode23, rtol = 1e-5, atol = 1e-7, "
                                            "log_step = 0.5, max_step = 0.1, max_steps = 100\n");
  EXPECT_EQ(loaded.settings.start, 1);
  EXPECT_EQ(loaded.settings.stop, 3);
  EXPECT_EQ(loaded.settings.solver, "ode23");
  EXPECT_EQ(loaded.settings.solver_options.rtol, 1e-5);
  EXPECT_EQ(loaded.settings.solver_options.atol, 1e-7);
  EXPECT_EQ(loaded.settings.log_step, 0.5);
  EXPECT_EQ(loaded.settings.solver_options.max_step, 0.1);
  EXPECT_EQ(loaded.settings.solver_options.max_steps, 100);
}

const std::string scaler = "subsystem scaler(u; gain = 2) -> y\n  y = gain*u\nend\n";

TEST(Subsystems, InstancesHaveTheirOwnScopeAndParameters) {
  EXPECT_DOUBLE_EQ(value_at(scaler + "y = scaler(t)\nlog y\n", "y")(0), 2 * t0);
  EXPECT_DOUBLE_EQ(value_at(scaler + "y = scaler(t, gain = 5)\nlog y\n", "y")(0), 5 * t0);
  // the caller's 'gain' is not the subsystem's
  EXPECT_DOUBLE_EQ(value_at(scaler + "param gain = 10\ny = scaler(t) + gain\nlog y\n", "y")(0), 2 * t0 + 10);
  std::string err = compile_error("k = 3\nsubsystem f(u) -> y\n  y = k*u\nend\nz = f(t)\n");
  EXPECT_THAT(err, HasSubstr("test.tdl:3:7: error: unknown name 'k'"));
}

TEST(Subsystems, NestAndGiveSeveralOutputs) {
  const std::string text = scaler +
                           "subsystem pair(u; k = 1) -> (twice, scaled)\n"
                           "  twice = scaler(u)\n"
                           "  scaled = scaler(twice, gain = k)\n"
                           "end\n"
                           "a, b = pair(t, k = 3)\n"
                           "P = pair(t)\n"
                           "c = P.scaled\n"
                           "log a, b, c\n";
  EXPECT_DOUBLE_EQ(value_at(text, "a")(0), 2 * t0);
  EXPECT_DOUBLE_EQ(value_at(text, "b")(0), 6 * t0);
  EXPECT_DOUBLE_EQ(value_at(text, "c")(0), 2 * t0);
  auto c = compile_text(text);
  EXPECT_GE(c->diagram().find("P/twice/y"), 0);  // nested instance names
}

TEST(Subsystems, FeedbackThroughASubsystem) {
  // x' = -x through a subsystem that sees x as its input
  const std::string text = "subsystem negate(u) -> y\n  y = -u\nend\nx = integrator(negate(x), initial = 1)\nlog x\n"
                           "simulate stop = 1, solver = ode4, step = 0.001\n";
  auto r = run_text(text);
  EXPECT_NEAR(r.log.find("x")->values.back(), std::exp(-1.0), 1e-12);
}

TEST(Files, UseBringsInSubsystemsRelativeToTheFile) {
  auto dir = scratch_directory("use");
  std::filesystem::create_directories(dir / "lib");
  write_file(dir / "lib" / "scaler.tdl", scaler);
  // used twice (directly and through another file): read once, no duplicate definitions
  write_file(dir / "lib" / "more.tdl", "use \"scaler.tdl\"\n");
  auto main = write_file(dir / "main.tdl", "use \"lib/scaler.tdl\"\nuse \"lib/more.tdl\"\ny = scaler(t, gain = 4)\nlog y\n");
  auto c = compile(language::load_diagram_file(main).diagram);
  Vector x, xdot;
  c->initial_state(x);
  c->evaluate(t0, x.data(), xdot.data());
  EXPECT_DOUBLE_EQ(c->signal(c->diagram().logs()[0].signal).value()(0), 4 * t0);
}

// After the using file's folder, `use` looks in the library path's folders in order
// (TERMINUS_PATH's, then the installed library): the first that has the file wins.
TEST(Files, UseSearchesTheFilesFolderThenTheLibraryPath) {
  auto dir = scratch_directory("use-path");
  std::filesystem::create_directories(dir / "first");
  std::filesystem::create_directories(dir / "second");
  std::filesystem::create_directories(dir / "work");
  write_file(dir / "first" / "scaler.tdl", "subsystem scaler(u; gain = 1) -> y\n  y = 2*gain*u\nend\n");
  write_file(dir / "second" / "scaler.tdl", scaler);
  write_file(dir / "second" / "other.tdl", "subsystem other(u) -> y\n  y = 3*u\nend\n");
  auto main = write_file(dir / "work" / "main.tdl", "use \"scaler.tdl\"\nuse \"other.tdl\"\ny = scaler(t, gain = 4) + other(t)\nlog y\n");
  language::LoadOptions o;
  o.library_path = {(dir / "first").string(), (dir / "second").string()};
  auto c = compile(language::load_diagram_file(main, o).diagram);
  Vector x, xdot;
  c->initial_state(x);
  c->evaluate(t0, x.data(), xdot.data());
  EXPECT_DOUBLE_EQ(c->signal(c->diagram().logs()[0].signal).value()(0), 8 * t0 + 3 * t0);  // first's scaler, second's other
  // beside the using file comes first
  write_file(dir / "work" / "scaler.tdl", scaler);
  c = compile(language::load_diagram_file(main, o).diagram);
  c->evaluate(t0, x.data(), xdot.data());
  EXPECT_DOUBLE_EQ(c->signal(c->diagram().logs()[0].signal).value()(0), 4 * t0 + 3 * t0);
  // where nothing has it, the error lists where it looked
  o.library_path = {(dir / "first").string()};
  try {
    language::load_diagram_file(main, o);
    FAIL();
  } catch (const DiagramError& e) {
    EXPECT_THAT(e.format(), HasSubstr("error: use \"other.tdl\": no such file in " + (dir / "work").string() + ", " + (dir / "first").string()));
  }
}

TEST(Files, TerminusPathComesBeforeTheInstalledLibrary) {
  ::setenv("TERMINUS_PATH", "/one:/two::/three", 1);
  const std::vector<std::string> path = language::default_library_path();
  ::unsetenv("TERMINUS_PATH");
  ASSERT_GE(path.size(), 4u);
  EXPECT_EQ(std::vector<std::string>(path.begin(), path.begin() + 3), (std::vector<std::string>{"/one", "/two", "/three"}));
  EXPECT_THAT(path.back(), ::testing::EndsWith("share/terminus/lib"));
}

TEST(Files, UseCycleIsAnErrorListingTheFiles) {
  auto dir = scratch_directory("use-cycle");
  write_file(dir / "a.tdl", "use \"b.tdl\"\nx = t\n");
  write_file(dir / "b.tdl", "use \"a.tdl\"\n");
  try {
    language::load_diagram_file((dir / "a.tdl").string());
    FAIL();
  } catch (const DiagramError& e) {
    EXPECT_THAT(e.format(), HasSubstr("b.tdl:1:1: error: use \"a.tdl\" makes a cycle of files"));
    EXPECT_THAT(e.format(), HasSubstr("note: uses " + std::filesystem::weakly_canonical(dir / "a.tdl").string()));
  }
}

TEST(Errors, SeveralIndependentErrorsAreAllReported) {
  try {
    language::load_diagram_text("test.tdl", "a = sinn(t)\nb = 2 *\nc = undefined_thing + 1\nd = t $\n");
    FAIL();
  } catch (const DiagramError& e) {
    EXPECT_GE(e.diagnostics().size(), 2u);
    std::string all = e.format();
    EXPECT_THAT(all, HasSubstr("test.tdl:4:7: error: unexpected character '$'"));
  }
  // syntax fine, several name errors
  try {
    language::load_diagram_text("test.tdl", "a = sinn(t)\nc = undefined_thing + 1\n");
    FAIL();
  } catch (const DiagramError& e) {
    EXPECT_EQ(e.diagnostics().size(), 2u);
    EXPECT_THAT(e.format(), HasSubstr("test.tdl:1:5: error: unknown block or function 'sinn'"));
    EXPECT_THAT(e.format(), HasSubstr("test.tdl:2:5: error: unknown name 'undefined_thing'"));
  }
}

TEST(Errors, ErrorsAreCappedAtTwenty) {
  std::string text;
  for (int i = 0; i < 100; ++i) text += "x" + std::to_string(i) + " = $\n";
  try {
    language::load_diagram_text("test.tdl", text);
    FAIL();
  } catch (const DiagramError& e) {
    EXPECT_LE(e.diagnostics().size(), 21u);
  }
}

TEST(Errors, HugeFilesAreRejectedWithTheLimit) {
  language::LoadOptions o;
  o.limits.max_file_bytes = 1000;
  try {
    language::load_diagram_text("test.tdl", std::string(2000, ' '), o);
    FAIL();
  } catch (const DiagramError& e) {
    EXPECT_THAT(e.format(), HasSubstr("file is 2000 bytes; the limit is 1000"));
  }
}

TEST(Errors, LongOperatorChainsAreBoundedNotRecursedWithoutLimit) {
  std::string text = "x = t";
  for (int i = 0; i < 20000; ++i) text += " + t";
  try {
    language::load_diagram_text("test.tdl", text + "\n");
    FAIL();
  } catch (const DiagramError& e) {
    EXPECT_THAT(e.format(), HasSubstr("more than 10000 operators in a row"));
  }
  std::string ok = "x = t";
  for (int i = 0; i < 2000; ++i) ok += " + t";
  EXPECT_NEAR(value_at(ok + "\nlog x\n", "x")(0), 2001 * t0, 1e-9);
}

// rows(X), cols(X), numel(X), size(X): constants from X's shape, wherever a constant goes.
TEST(Sizes, AreConstantsFromTheShapesOfSignals) {
  const std::string text =
      "A = [1, 2, 3; 4, 5, 6] + 0*t\n"
      "X = integrator(-X, initial = ones(cols(A), 1))\n"
      "B = eye(rows(A))*rows(A) + zeros(rows(A), rows(A))\n"
      "y = reshape(X, 1, numel(X))\n"
      "s = size(A')\n"
      "log B, y, s\n";
  EXPECT_EQ(evaluate_logged(text, "B", 0), (2 * Matrix::Identity(2, 2)).eval());
  EXPECT_EQ(evaluate_logged(text, "y", 0), Matrix::Ones(1, 3));
  EXPECT_EQ(evaluate_logged(text, "s", 0), (Matrix(1, 2) << 3, 2).finished());
}

// A Sylvester subsystem without its size as a parameter: 3x2 and 2x2 from one definition,
// each against A X - X B = C solved directly.
TEST(Sizes, MakeSubsystemsShapeGeneric) {
  const std::string subsystem =
      "subsystem sylvester(A, B, C; gain = 10) -> X\n"
      "  X = integrator(reshape(dx, rows(A), cols(B)), initial = zeros(rows(A), cols(B)))\n"
      "  K = kron(eye(cols(B)), A) - kron(B', eye(rows(A)))\n"
      "  dx = K \\ vec(-gain*(A*X - X*B - C))\n"
      "end\n";
  for (int rows : {3, 2}) {
    const std::string a = rows == 3 ? "[4, 1, 0; 0.5, 3, 0; 0, 0, 2]" : "[4, 1; 0.5, 3]";
    const std::string c = rows == 3 ? "[1, 2; 3, 4; 5, 6]" : "[1, 2; 3, 4]";
    auto r = run_text(subsystem + "A = " + a + "\nB = [-1, 0; 0, -2]\nC = " + c + "\nX = sylvester(A, B, C)\nlog X\n"
                      "simulate stop = 3, solver = ode45, rtol = 1e-10, atol = 1e-12\n");
    ASSERT_EQ(r.summary.status, RunStatus::completed) << r.summary.message;
    const Matrix x = r.log.find("X")->sample(r.log.find("X")->samples() - 1);
    Matrix A = rows == 3 ? (Matrix(3, 3) << 4, 1, 0, 0.5, 3, 0, 0, 0, 2).finished() : (Matrix(2, 2) << 4, 1, 0.5, 3).finished();
    Matrix C = rows == 3 ? (Matrix(3, 2) << 1, 2, 3, 4, 5, 6).finished() : (Matrix(2, 2) << 1, 2, 3, 4).finished();
    const Matrix B = (Matrix(2, 2) << -1, 0, 0, -2).finished();
    ASSERT_EQ(x.rows(), rows);
    EXPECT_LT((A * x - x * B - C).cwiseAbs().maxCoeff(), 1e-8) << rows;
  }
}

// The shapes are found upstream first without recursion: a chain of 10^5 blocks takes no deep stack.
TEST(Sizes, OfTheEndOfALongChainNeedNoDeepStack) {
  std::string text = "x0 = [t; t]\n";
  for (int i = 1; i <= 100000; ++i) text += "x" + std::to_string(i) + " = x" + std::to_string(i - 1) + " + 1\n";
  text += "n = rows(x100000)\nlog n\n";
  EXPECT_EQ(evaluate_logged(text, "n", 0)(0), 2.0);
}

TEST(Sizes, OfASignalWhoseShapeIsNotKnownYetIsALocatedError) {
  EXPECT_THAT(compile_error("x = integrator(u)\nn = rows(x)\nu = ones(n, 1)\n"),
              HasSubstr("test.tdl:2:10: error: rows(x): its shape is not known here"));
  EXPECT_THAT(compile_error("A = eye(2)\nn = rows(A, 1)\n"), HasSubstr("'rows' takes 1 argument, 2 given"));
}

}  // namespace

namespace {

// A misspelt name's error carries the closest known name as its fix, at the name's place (the
// language server's quick fix); a name with nothing close carries none.
TEST(Language, AMisspeltNameCarriesItsClosestMatchAsTheFix) {
  struct Case {
    const char* text;
    int line, column, length;
    const char* fix;
  };
  const Case cases[] = {
      {"param kappa = 5\nx = integrator(-kapa*x, initial = 1)\n", 2, 17, 4, "kappa"},
      {"x = integrater(-x, initial = 1)\n", 1, 5, 10, "integrator"},
      {"x = integrator(-x, initial = 1)\nsimulate stop = 1, solver = radou5\n", 2, 29, 6, "radau5"},
      {"x = integrator(-x, initial = 1)\nsimulate stpo = 1\n", 2, 10, 4, "stop"},
      {"subsystem s(u; gain = 1) -> y\n  y = gain*u\nend\nx = s(t, gian = 2)\n", 4, 10, 4, "gain"},
      {"x = integrator(-x, initial = 1)\ny = zzzzzzzz\n", 2, 5, 8, ""},
  };
  for (const auto& c : cases) {
    try {
      language::load_diagram_text("fix.tdl", c.text);
      ADD_FAILURE() << c.text;
    } catch (const DiagramError& e) {
      ASSERT_EQ(e.diagnostics().size(), 1u) << e.format();
      const Diagnostic& d = e.diagnostics()[0];
      EXPECT_EQ(d.replacement, c.fix) << e.format();
      EXPECT_EQ(d.location.line, c.line) << e.format();
      EXPECT_EQ(d.location.column, c.column) << e.format();
      EXPECT_EQ(d.location.length, c.length) << e.format();
      if (*c.fix) EXPECT_THAT(d.message, HasSubstr(std::string("; did you mean '") + c.fix + "'?"));
    }
  }
}

}  // namespace
