// `terminus fmt`: the layout's rules on small texts written out by hand, and over every shipped
// diagram and every example of the language reference: formatting is idempotent and what it
// gives compiles to the same blocks, connections, parameters, logs and settings as the original.
#include "core/language/format.hpp"
#include "core/language/front_end.hpp"
#include "core/language/lexer.hpp"
#include "core/settings.hpp"
#include "tests/support/cli.hpp"

#include <gtest/gtest.h>

#include <filesystem>

using namespace terminus;
using terminus::testing::run_cli;
using terminus::testing::slurp;

namespace {

std::string formatted(const std::string& text) {
  std::vector<Diagnostic> errors;
  auto out = language::format_diagram("test.tdl", text, errors);
  EXPECT_TRUE(out.has_value()) << (errors.empty() ? "" : errors.front().format());
  return out.value_or("");
}

TEST(Format, SpacesOperatorsAsTheLayoutSays) {
  EXPECT_EQ(formatted("x=a+b*c-d/e\\f^2\n"), "x = a + b*c - d/e \\ f^2\n");
  EXPECT_EQ(formatted("y = - x' .* z.^2\n"), "y = -x'.*z.^2\n");
  EXPECT_EQ(formatted("z=f( a ,b,k=1 )\n"), "z = f(a, b, k = 1)\n");
  EXPECT_EQ(formatted("w = x(1 : 3, :)\n"), "w = x(1:3, :)\n");
  EXPECT_EQ(formatted("q = a<=b\n"), "q = a <= b\n");
  EXPECT_EQ(formatted("r = 2^-1\n"), "r = 2^-1\n");
}

TEST(Format, KeepsWhatSpacesMeanInsideBrackets) {
  // [a -b] is two elements and [a - b] one (MATLAB's rule): neither becomes the other.
  EXPECT_EQ(formatted("m = [1 2;3 4]\n"), "m = [1 2; 3 4]\n");
  EXPECT_EQ(formatted("m = [a -b]\n"), "m = [a -b]\n");
  EXPECT_EQ(formatted("m = [a-b]\n"), "m = [a - b]\n");
  EXPECT_EQ(formatted("m = [a - b]\n"), "m = [a - b]\n");
  EXPECT_EQ(formatted("m = [ a , b (1) ]\n"), "m = [a, b (1)]\n");
  EXPECT_EQ(formatted("m = [f(a -b)]\n"), "m = [f(a - b)]\n");
}

TEST(Format, AlignsTheEqualsOfConsecutiveDefinitionsAndParams) {
  EXPECT_EQ(formatted("a = 1\nlong_name = 2\n\nb = 3\n"), "a         = 1\nlong_name = 2\n\nb = 3\n");
  EXPECT_EQ(formatted("param k = 1\nparam gain = 2\nx = k\n"), "param k    = 1\nparam gain = 2\nx = k\n");
  EXPECT_EQ(formatted("X, E = f(u)\nS = g(E)\n"), "X, E = f(u)\nS    = g(E)\n");
}

TEST(Format, KeepsCommentsWhereTheyAre) {
  EXPECT_EQ(formatted("# a header\n\n\n\nx = 1   # one\nlonger = 2 # two\n"),
            "# a header\n\nx      = 1  # one\nlonger = 2  # two\n");
  // A comment far from its neighbours' code stays beside its own.
  EXPECT_EQ(formatted("x = 1 # near\ny = a + b + c + d + e + f + g + h + i # far\n"),
            "x = 1  # near\ny = a + b + c + d + e + f + g + h + i  # far\n");
  EXPECT_EQ(formatted("subsystem s(u) -> y\n# inside\ny = u\n   # last\nend\n"),
            "subsystem s(u) -> y\n  # inside\n  y = u\n  # last\nend\n");
  EXPECT_EQ(formatted("\n\nx = 1\n\n\n"), "x = 1\n");
}

TEST(Format, ContinuesABrokenLineUnderItsOpenBracket) {
  EXPECT_EQ(formatted("y = f(a,\n b)\n"), "y = f(a,\n      b)\n");
  EXPECT_EQ(formatted("m = [1, 2   # first row\n 3, 4]\n"), "m = [1, 2  # first row\n     3, 4]\n");
  EXPECT_EQ(formatted("y = a + ...   more\n  b\n"), "y = a + ... more\n    b\n");
  EXPECT_EQ(formatted("yy = 1\ny = f(a,\nb)\n"), "yy = 1\ny  = f(a,\n       b)\n");
}

TEST(Format, KeepsTheLogStatementApartFromTheFunction) {
  EXPECT_EQ(formatted("x = t\nlog (x)\n"), "x = t\nlog (x)\n");
  EXPECT_EQ(formatted("x = log (t)\n"), "x = log(t)\n");
}

TEST(Format, RefusesAFileThatDoesNotParse) {
  std::vector<Diagnostic> errors;
  EXPECT_FALSE(language::format_diagram("bad.tdl", "x = )\n", errors).has_value());
  ASSERT_FALSE(errors.empty());
  EXPECT_EQ(errors.front().location.line, 1);
}

// ---- over every shipped diagram and the reference's examples -------------------------------

struct Case {
  std::string name, text;
};

std::vector<Case> shipped() {
  std::vector<Case> out;
  const std::string root = TERMINUS_SOURCE_DIR;
  for (const char* folder : {"diagrams", "examples"})
    for (const auto& e : std::filesystem::recursive_directory_iterator(root + "/" + folder))
      if (e.path().extension() == ".tdl") out.push_back({e.path().string(), slurp(e.path().string())});
  const std::string doc = slurp(root + "/docs/LANGUAGE.md");
  int i = 0;
  for (size_t pos = 0; (pos = doc.find("```tdl\n", pos)) != std::string::npos;) {
    pos += 7;
    const size_t end = doc.find("```", pos);
    // named as if it lived in diagrams/, so `use "lib/znn.tdl"` finds the library
    out.push_back({root + "/diagrams/reference-example-" + std::to_string(++i) + ".tdl", doc.substr(pos, end - pos)});
    pos = end + 3;
  }
  return out;
}

bool same_value(const ParamValue& a, const ParamValue& b) {
  if (a.index() != b.index()) return false;
  if (const auto* s = std::get_if<std::string>(&a)) return *s == std::get<std::string>(b);
  const Matrix& x = std::get<Matrix>(a);
  const Matrix& y = std::get<Matrix>(b);
  return x.rows() == y.rows() && x.cols() == y.cols() && (x.array() == y.array()).all();
}

// The same blocks (name, type, parameters, what drives each input), logs and settings.
void expect_same_diagram(const language::LoadedDiagram& a, const language::LoadedDiagram& b, const std::string& name) {
  ASSERT_EQ(a.diagram.size(), b.diagram.size()) << name;
  for (int i = 0; i < a.diagram.size(); ++i) {
    const DiagramBlock& x = a.diagram.block(i);
    const DiagramBlock& y = b.diagram.block(i);
    EXPECT_EQ(x.name, y.name) << name;
    EXPECT_EQ(x.type, y.type) << name << ": " << x.name;
    EXPECT_EQ(x.inputs, y.inputs) << name << ": " << x.name;
    ASSERT_EQ(!x.params, !y.params) << name << ": " << x.name;
    if (!x.params) continue;
    ASSERT_EQ(x.params->values().size(), y.params->values().size()) << name << ": " << x.name;
    for (const auto& [key, value] : x.params->values()) {
      ASSERT_TRUE(y.params->has(key)) << name << ": " << x.name << "." << key;
      EXPECT_TRUE(same_value(value, y.params->values().at(key))) << name << ": " << x.name << "." << key;
    }
  }
  ASSERT_EQ(a.diagram.logs().size(), b.diagram.logs().size()) << name;
  for (size_t i = 0; i < a.diagram.logs().size(); ++i) {
    EXPECT_EQ(a.diagram.logs()[i].name, b.diagram.logs()[i].name) << name;
    EXPECT_EQ(a.diagram.logs()[i].signal, b.diagram.logs()[i].signal) << name;
  }
  EXPECT_EQ(a.settings_given, b.settings_given) << name;
  EXPECT_EQ(a.settings.solver, b.settings.solver) << name;
  for (const Setting& s : settings_table())
    if (s.kind != SettingKind::solver) EXPECT_EQ(s.get(a.settings), s.get(b.settings)) << name << ": " << s.name;
}

TEST(Format, EveryShippedDiagramIsFormattedAndFormattingChangesNothingTheSecondTime) {
  const auto cases = shipped();
  ASSERT_GE(cases.size(), 40u);
  for (const auto& c : cases) {
    std::vector<Diagnostic> errors;
    const auto once = language::format_diagram(c.name, c.text, errors);
    ASSERT_TRUE(once) << c.name;
    const auto twice = language::format_diagram(c.name, *once, errors);
    ASSERT_TRUE(twice) << c.name;
    EXPECT_EQ(*once, *twice) << c.name;
    EXPECT_EQ(*once, c.text) << c.name << " is not formatted: run terminus fmt on it";
  }
}

// The text with its layout undone where layout means nothing: outside [ ], no space or two
// between tokens (by turns) where none is needed, one between words, indentation and
// alignment gone, every blank line doubled. Inside [ ] and around comments, the text is kept.
std::string scrambled(const std::string& name, const std::string& text) {
  auto file = std::make_shared<const SourceFile>(SourceFile{name, text});
  std::vector<Diagnostic> errors;
  const auto tokens = language::tokenize(file, errors);
  std::string out;
  int brackets = 0;
  size_t from = 0;
  auto word = [](const language::Token& t) {
    return t.kind == language::TokenKind::identifier || t.kind == language::TokenKind::keyword ||
           t.kind == language::TokenKind::number || t.kind == language::TokenKind::string;
  };
  for (size_t i = 0; i < tokens.size(); ++i) {
    const auto& t = tokens[i];
    const std::string gap = text.substr(from, t.offset - from);
    const bool plain = gap.find_first_not_of(" \t") == std::string::npos;
    const bool line_start = i == 0 || tokens[i - 1].kind == language::TokenKind::newline;
    if (!plain || brackets > 0) out += gap;
    else if (line_start) out += i % 2 ? "" : "   ";
    else if (word(tokens[i - 1]) && word(t)) out += " ";
    else if (t.kind == language::TokenKind::dot || t.kind == language::TokenKind::apostrophe ||
             t.kind == language::TokenKind::dot_apostrophe || (tokens[i - 1].text == "log" && t.kind == language::TokenKind::left_paren)) out += gap;
    else out += i % 2 ? "" : "  ";
    out += text.substr(t.offset, t.length);
    if (t.kind == language::TokenKind::newline && line_start && plain && i > 0) out += "\n";
    if (t.kind == language::TokenKind::left_bracket) ++brackets;
    if (t.kind == language::TokenKind::right_bracket) --brackets;
    from = t.offset + t.length;
  }
  return out;
}

TEST(Format, AScrambledDiagramFormatsBackToTheOriginalAndCompilesToTheSameBlocks) {
  for (const auto& c : shipped()) {
    const std::string text = scrambled(c.name, c.text);
    ASSERT_NE(text, c.text) << c.name;
    std::vector<Diagnostic> errors;
    const auto once = language::format_diagram(c.name, text, errors);
    ASSERT_TRUE(once) << c.name << "\n" << text << (errors.empty() ? "" : errors.front().format());
    EXPECT_EQ(*once, c.text) << c.name << "\nscrambled:\n" << text;
    expect_same_diagram(language::load_diagram_text(c.name, c.text), language::load_diagram_text(c.name, text), c.name + " (scrambled)");
  }
}

TEST(Format, AnUnformattedTextFormatsToTheSameDiagram) {
  // A text laid out badly by hand: the same network as the reference's first example.
  const std::string root = TERMINUS_SOURCE_DIR;
  const std::string name = root + "/diagrams/unformatted.tdl";
  const std::string text =
      "param kappa=5\nparam delta =0.5\nA=[sin(3 * t),cos(3*t) ;-cos(3*t), sin(3*t)]\n"
      "X=integrator( dX,initial=zeros(2,2) )\nE=A * X-eye(2)   # eq. (20)\n"
      "dX=A\\(-der(A)* X-kappa *terminal(E,delta=delta))\n\n\n\nlog X,E , norm(E) as J_E\n"
      "simulate stop=10,solver=ode4,step=1e-4\n";
  std::vector<Diagnostic> errors;
  const auto once = language::format_diagram(name, text, errors);
  ASSERT_TRUE(once);
  EXPECT_EQ(*once,
            "param kappa = 5\nparam delta = 0.5\nA  = [sin(3*t), cos(3*t); -cos(3*t), sin(3*t)]\n"
            "X  = integrator(dX, initial = zeros(2, 2))\nE  = A*X - eye(2)  # eq. (20)\n"
            "dX = A \\ (-der(A)*X - kappa*terminal(E, delta = delta))\n\nlog X, E, norm(E) as J_E\n"
            "simulate stop = 10, solver = ode4, step = 1e-4\n");
  expect_same_diagram(language::load_diagram_text(name, text), language::load_diagram_text(name, *once), name);
}

TEST(FormatCommand, ChecksAndFormatsInPlace) {
  const auto dir = terminus::testing::scratch_directory("fmt");
  const std::string file = terminus::testing::write_file(dir / "a.tdl", "x=1\n");
  terminus::testing::write_file(dir / "b.md", "text\n```tdl\ny=2 # c\n```\n");
  auto check = run_cli("fmt --check " + dir.string());
  EXPECT_EQ(check.exit_code, 1);
  EXPECT_NE(check.out.find("not formatted: " + file), std::string::npos) << check.out;
  EXPECT_EQ(slurp(file), "x=1\n");  // --check writes nothing
  EXPECT_EQ(run_cli("fmt " + dir.string()).exit_code, 0);
  EXPECT_EQ(slurp(file), "x = 1\n");
  EXPECT_EQ(slurp((dir / "b.md").string()), "text\n```tdl\ny = 2  # c\n```\n");
  EXPECT_EQ(run_cli("fmt --check " + dir.string()).exit_code, 0);
  terminus::testing::write_file(dir / "c.tdl", "x = )\n");
  auto bad = run_cli("fmt " + dir.string());
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("c.tdl:1:"), std::string::npos) << bad.err;
  std::filesystem::remove_all(dir);
}

}  // namespace
