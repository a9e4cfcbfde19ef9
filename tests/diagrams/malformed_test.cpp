// The malformed-file corpus: every file exits with code 2 and an error at the place
// its first line names ("# expect LINE:COL message").
#include "tests/support/cli.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>

using namespace terminus::testing;

namespace {

std::vector<std::string> corpus() {
  std::vector<std::string> files;
  for (const auto& entry : std::filesystem::directory_iterator(std::string(TERMINUS_SOURCE_DIR) + "/tests/diagrams/malformed"))
    if (entry.path().extension() == ".tdl") files.push_back(entry.path().string());
  std::sort(files.begin(), files.end());
  return files;
}

TEST(MalformedCorpus, HasAtLeastFiftyFiles) { EXPECT_GE(corpus().size(), 50u); }

class Malformed : public ::testing::TestWithParam<std::string> {};

TEST_P(Malformed, ExitsWithCode2AndALocatedError) {
  const std::string path = GetParam();
  std::string text = slurp(path);
  ASSERT_EQ(text.rfind("# expect ", 0), 0u) << "first line must say what to expect";
  std::string header = text.substr(9, text.find('\n') - 9);
  std::string where = header.substr(0, header.find(' '));
  std::string message = header.substr(header.find(' ') + 1);

  auto r = run_cli("check '" + path + "'");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  bool found = false;
  std::istringstream lines(r.err);
  for (std::string line; std::getline(lines, line);)
    if (line.rfind(path + ":" + where, 0) == 0 && line.find(": error: ") != std::string::npos && line.find(message) != std::string::npos)
      found = true;
  EXPECT_TRUE(found) << "expected " << path << ":" << where << ": error: ..." << message << "\ngot:\n" << r.err;
  EXPECT_EQ(r.out, "");
}

INSTANTIATE_TEST_SUITE_P(Corpus, Malformed, ::testing::ValuesIn(corpus()), [](const auto& info) {
  return std::filesystem::path(info.param).stem().string();
});

}  // namespace
