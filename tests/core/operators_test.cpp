// The operator table against the block registry: every block type the language lowers an
// operator to exists, and takes every parameter the front end gives it.
#include "core/language/operators.hpp"
#include "core/registry.hpp"

#include <gtest/gtest.h>

#include <algorithm>

using namespace terminus;

namespace {

TEST(OperatorTable, EveryRowIsARegisteredBlockWithThoseParameters) {
  const auto rows = language::operators::operator_blocks();
  ASSERT_EQ(rows.size(), 14u);
  for (const auto& row : rows) {
    ASSERT_TRUE(BlockRegistry::instance().has(row.type)) << "the language lowers to '" << row.type << "', which no block registers";
    const BlockDoc& doc = BlockRegistry::instance().doc(row.type);
    for (const auto& param : row.params) {
      const bool known = std::any_of(doc.params.begin(), doc.params.end(), [&](const ParamDoc& p) { return p.name == param; });
      EXPECT_TRUE(known) << "block '" << row.type << "' has no parameter '" << param << "', which the language gives it";
    }
  }
}

}  // namespace
