// Every block's documentation against its constructor: a parameter that `terminus blocks`
// lists with a default must be one the constructor reads, and accept that default. (The
// activations' documentation is read off their constructors; the other blocks still write
// a BlockDoc beside the constructor, and this is what keeps the two equal.)
#include "core/registry.hpp"

#include <gtest/gtest.h>

#include <cmath>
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

}  // namespace
