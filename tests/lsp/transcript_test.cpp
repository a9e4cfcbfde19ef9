// The language server driven by recorded JSON-RPC transcripts (tests/lsp/transcripts/*.json):
// each sends a client's messages and expects the server's, in order. An expected message is a
// pattern: objects match by the keys they name, arrays element by element, scalars exactly;
// {"$contains": "text"} matches a string holding the text, {"$length": n} an array of n, and
// {"$some": [patterns]} an array with, for each pattern, an element it matches, and
// {"$none": [patterns]} one where no element matches any of them. In every string,
// ${SOURCE} is the source tree; a value "${TEXT:path}" is that file's text.
#include "lsp/json_rpc.hpp"
#include "lsp/server.hpp"
#include "tests/support/cli.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>

using nlohmann::json;

namespace {

const std::string source = TERMINUS_SOURCE_DIR;

json substitute(const json& j) {
  if (j.is_string()) {
    std::string s = j;
    if (s.rfind("${TEXT:", 0) == 0) return terminus::testing::slurp(source + "/" + s.substr(7, s.size() - 8));
    for (size_t at; (at = s.find("${SOURCE}")) != std::string::npos;) s.replace(at, 9, source);
    return s;
  }
  json out = j;
  if (j.is_object()) {
    out = json::object();
    for (auto& [key, value] : j.items()) out[substitute(key).get<std::string>()] = substitute(value);
  }
  if (j.is_array())
    for (size_t i = 0; i < j.size(); ++i) out[i] = substitute(j[i]);
  return out;
}

// "" when `actual` matches `pattern`, else where and why not.
std::string mismatch(const json& pattern, const json& actual, const std::string& at) {
  if (pattern.is_object() && pattern.contains("$contains")) {
    if (!actual.is_string()) return at + ": not a string: " + actual.dump();
    const std::string want = pattern["$contains"];
    return actual.get<std::string>().find(want) == std::string::npos ? at + ": '" + actual.get<std::string>() + "' lacks '" + want + "'" : "";
  }
  if (pattern.is_object() && pattern.contains("$length"))
    return actual.is_array() && actual.size() == pattern["$length"].get<size_t>() ? "" : at + ": not an array of " + pattern["$length"].dump() + ": " + actual.dump();
  if (pattern.is_object() && pattern.contains("$some")) {
    if (!actual.is_array()) return at + ": not an array: " + actual.dump();
    for (const auto& p : pattern["$some"]) {
      bool found = false;
      for (const auto& a : actual) found = found || mismatch(p, a, at).empty();
      if (!found) return at + ": no element matches " + p.dump() + " in " + actual.dump().substr(0, 2000);
    }
    return "";
  }
  if (pattern.is_object() && pattern.contains("$none")) {
    if (!actual.is_array()) return at + ": not an array: " + actual.dump();
    for (const auto& p : pattern["$none"])
      for (const auto& a : actual)
        if (mismatch(p, a, at).empty()) return at + ": an element matches " + p.dump() + ": " + a.dump();
    return "";
  }
  if (pattern.is_object()) {
    if (!actual.is_object()) return at + ": not an object: " + actual.dump();
    for (const auto& [key, value] : pattern.items()) {
      if (!actual.contains(key)) return at + ": no key '" + key + "' in " + actual.dump().substr(0, 2000);
      if (auto m = mismatch(value, actual[key], at + "." + key); !m.empty()) return m;
    }
    return "";
  }
  if (pattern.is_array()) {
    if (!actual.is_array() || actual.size() != pattern.size()) return at + ": expected " + pattern.dump() + ", got " + actual.dump();
    for (size_t i = 0; i < pattern.size(); ++i)
      if (auto m = mismatch(pattern[i], actual[i], at + "[" + std::to_string(i) + "]"); !m.empty()) return m;
    return "";
  }
  return pattern == actual ? "" : at + ": expected " + pattern.dump() + ", got " + actual.dump();
}

class Transcript : public ::testing::TestWithParam<std::string> {};

TEST_P(Transcript, TheServerAnswersAsRecorded) {
  const json transcript = json::parse(terminus::testing::slurp(GetParam()));
  std::stringstream in, out;
  std::vector<json> expected;
  for (const auto& step : transcript.at("steps")) {
    if (step.contains("send")) terminus::lsp::write_message(in, substitute(step["send"]));
    if (step.contains("expect")) expected.push_back(substitute(step["expect"]));
  }
  const int code = terminus::lsp::serve(in, out);
  EXPECT_EQ(code, transcript.value("exit_code", 0));
  std::vector<json> answers;
  while (auto m = terminus::lsp::read_message(out)) answers.push_back(*m);
  ASSERT_EQ(answers.size(), expected.size()) << "the server sent:\n" << [&] {
    std::string all;
    for (const auto& a : answers) all += a.dump().substr(0, 400) + "\n";
    return all;
  }();
  for (size_t i = 0; i < expected.size(); ++i) EXPECT_EQ(mismatch(expected[i], answers[i], "message " + std::to_string(i)), "");
}

std::vector<std::string> transcripts() {
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(source + "/tests/lsp/transcripts")) files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  return files;
}

INSTANTIATE_TEST_SUITE_P(Recorded, Transcript, ::testing::ValuesIn(transcripts()),
                         [](const auto& info) { return std::filesystem::path(info.param).stem().string(); });

}  // namespace
