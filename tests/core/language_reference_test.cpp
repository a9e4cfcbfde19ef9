// Every ```tdl example in docs/LANGUAGE.md compiles, so the reference stays true.
#include "core/compiled_diagram.hpp"
#include "core/language/front_end.hpp"
#include "tests/support/cli.hpp"

#include <gtest/gtest.h>

using namespace terminus;

namespace {

std::vector<std::string> examples() {
  std::string doc = terminus::testing::slurp(std::string(TERMINUS_SOURCE_DIR) + "/docs/LANGUAGE.md");
  std::vector<std::string> out;
  size_t pos = 0;
  while ((pos = doc.find("```tdl\n", pos)) != std::string::npos) {
    pos += 7;
    size_t end = doc.find("```", pos);
    out.push_back(doc.substr(pos, end - pos));
    pos = end + 3;
  }
  return out;
}

TEST(LanguageReference, HasExamples) { EXPECT_GE(examples().size(), 9u); }

TEST(LanguageReference, EveryExampleCompiles) {
  int i = 0;
  for (const auto& text : examples()) {
    ++i;
    // named as if it lived in diagrams/, so `use "lib/znn.tdl"` finds the real library
    std::string name = std::string(TERMINUS_SOURCE_DIR) + "/diagrams/reference-example-" + std::to_string(i) + ".tdl";
    try {
      compile(language::load_diagram_text(name, text).diagram);
    } catch (const DiagramError& e) {
      ADD_FAILURE() << "example " << i << ":\n" << text << "\n" << e.format();
    }
  }
}

}  // namespace

namespace {

// The reference names every setting and every solver that the tables declare, so a new
// one cannot go undocumented.
TEST(LanguageReference, NamesEverySettingAndEverySolver) {
  const std::string doc = terminus::testing::slurp(std::string(TERMINUS_SOURCE_DIR) + "/docs/LANGUAGE.md");
  for (const auto& name : setting_names()) EXPECT_NE(doc.find("`" + name + "`"), std::string::npos) << name;
  for (const auto& name : solver_names()) EXPECT_NE(doc.find("`" + name + "`"), std::string::npos) << name;
}

}  // namespace
