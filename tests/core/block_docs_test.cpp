// Every block's documentation against its constructor: a parameter that `terminus blocks`
// lists with a default must be one the constructor reads, and accept that default; the
// ports it lists must be the ports the constructor declares, in order. (The activations'
// documentation is read off their constructors; the other blocks still write a BlockDoc
// beside the constructor, and this is what keeps the two equal.)
#include "core/registry.hpp"
#include "tests/support/derivative_samples.hpp"
#include "tests/support/diagram_helpers.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <set>
#include <optional>
#include <string>

using namespace terminus;

namespace {

// The value a documented default stands for: a number (or inf), or a quoted string; nullopt
// for what is not a literal ("none", "" for a required parameter).
std::optional<ParamValue> literal(const std::string& text) {
  if (text.size() >= 2 && text.front() == '"' && text.back() == '"') return ParamValue(text.substr(1, text.size() - 2));
  if (text == "inf") return ParamValue(Matrix::Constant(1, 1, INFINITY));
  if (text == "-inf") return ParamValue(Matrix::Constant(1, 1, -INFINITY));
  try {
    size_t used = 0;
    const double v = std::stod(text, &used);
    if (used == text.size()) return ParamValue(Matrix::Constant(1, 1, v));
  } catch (const std::exception&) {
  }
  return std::nullopt;
}

TEST(BlockDocs, EveryDocumentedDefaultIsReadAndAcceptedByTheConstructor) {
  const BlockRegistry& r = BlockRegistry::instance();
  int checked = 0;
  for (const auto& type : r.names()) {
    for (const auto& doc : r.doc(type).params) {
      const auto value = literal(doc.default_value);
      if (!value) continue;
      Params params{{doc.name, *value}};
      try {
        r.create(type, params);
      } catch (const ParameterError& e) {
        // Only a different, required parameter may stop the block from being built alone.
        EXPECT_NE(e.parameter(), doc.name) << type << ": its documented default " << doc.name << " = " << doc.default_value
                                           << " is refused: " << e.what();
        continue;
      }
      EXPECT_TRUE(params.unused().empty()) << type << " documents '" << doc.name << "' but its constructor never reads it";
      ++checked;
    }
  }
  EXPECT_GE(checked, 40);  // most documented parameters are checked, not skipped
}

// The documented port list against a built block's: "u1..un" stands for u1, u2, ... (at least
// one), and a conditional port may be absent.
std::string port_mismatch(const std::vector<PortDoc>& documented, const std::vector<std::string>& actual) {
  size_t i = 0;
  for (const PortDoc& d : documented) {
    const size_t dots = d.name.find("..");
    if (dots == std::string::npos) {
      if (d.conditional && (i >= actual.size() || actual[i] != d.name)) continue;  // not declared for these parameters
      if (i >= actual.size() || actual[i] != d.name) return "expected '" + d.name + "' at port " + std::to_string(i + 1);
      ++i;
      continue;
    }
    const std::string stem = d.name.substr(0, dots - 1);  // "u" of "u1..un"
    const size_t first = i;
    while (i < actual.size() && actual[i] == stem + std::to_string(i - first + 1)) ++i;
    if (i == first) return "expected '" + stem + "1' at port " + std::to_string(i + 1);
  }
  if (i != actual.size()) return "port '" + actual[i] + "' is not documented";
  return "";
}

std::vector<std::string> names(int count, const std::function<std::string(int)>& name) {
  std::vector<std::string> out;
  for (int p = 0; p < count; ++p) out.push_back(name(p));
  return out;
}

// Each block as its derivative sample builds it (every registered block has one).
TEST(BlockDocs, EveryDocumentedPortListIsTheOneTheConstructorDeclares) {
  const BlockRegistry& r = BlockRegistry::instance();
  std::set<std::string> checked;
  for (const auto& sample : terminus::testing::derivative_samples()) {
    auto c = terminus::testing::compile_text(std::string(terminus::testing::derivative_sample_inputs) + sample.definition + "\n");
    const BlockDoc& doc = r.doc(sample.block);
    for (int b = 0; b < c->diagram().size(); ++b) {
      const DiagramBlock& e = c->diagram().block(b);
      if (e.type != sample.block) continue;
      const Block& block = *e.block;
      EXPECT_EQ(port_mismatch(doc.inputs, names(block.input_count(), [&](int p) { return block.input_name(p); })), "")
          << sample.block << "'s inputs";
      EXPECT_EQ(port_mismatch(doc.outputs, names(block.output_count(), [&](int p) { return block.output_name(p); })), "")
          << sample.block << "'s outputs";
      checked.insert(sample.block);
    }
  }
  EXPECT_EQ(checked.size(), r.names().size());
}

}  // namespace
