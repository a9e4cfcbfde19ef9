// The protocol's places (LSP 3.17, "Position": characters in UTF-16 code units) and URIs.
#include "lsp/protocol.hpp"

#include <gtest/gtest.h>

using namespace terminus::lsp;

namespace {

TEST(Protocol, CountsCharactersInUtf16Units) {
  // "é" is two bytes and one unit; "𝑥" (U+1D465) four bytes and two units (a surrogate pair).
  const std::string line = "a\xC3\xA9 = \xF0\x9D\x91\xA5 + b";
  EXPECT_EQ(utf16_units(line, 1), 1);   // after a
  EXPECT_EQ(utf16_units(line, 3), 2);   // after é
  EXPECT_EQ(utf16_units(line, 6), 5);   // "aé = " is 6 bytes, 5 units
  EXPECT_EQ(utf16_units(line, 10), 7);  // after 𝑥
  EXPECT_EQ(utf16_units(line, static_cast<int>(line.size())), 11);
  for (int bytes : {0, 1, 3, 6, 10, 14})
    EXPECT_EQ(byte_count(line, utf16_units(line, bytes)), bytes) << bytes;
  EXPECT_EQ(byte_count(line, 100), static_cast<int>(line.size()) + 100 - 11);  // past the end, as a client may ask
}

TEST(Protocol, AHoverPositionAfterAWideCharacterFindsTheName) {
  const std::string text = "# \xF0\x9D\x91\xA5\nx\xC3\xA9 = 1  # y\n";
  // Line 1 (0-based): "1" is at unit 5 (x, é, space, =, space) and byte 6, column 7.
  EXPECT_EQ(place(text, {{"line", 1}, {"character", 5}}), std::make_pair(2, 7));
  EXPECT_EQ(place(text, {{"line", 0}, {"character", 4}}), std::make_pair(1, 7));  // after the pair
}

TEST(Protocol, RangesAreInUnits) {
  auto file = std::make_shared<const terminus::SourceFile>(terminus::SourceFile{"r.tdl", "\xC3\xA9\xC3\xA9 = kapa\n"});
  const terminus::SourceLocation where{file, 1, 8, 4};  // kapa: byte column 8
  const auto r = range(where);
  EXPECT_EQ(r["start"]["character"], 5);
  EXPECT_EQ(r["end"]["character"], 9);
}

TEST(Protocol, UrisAndPaths) {
  EXPECT_EQ(uri_of("/a b/c%.tdl"), "file:///a%20b/c%25.tdl");
  EXPECT_EQ(path_of("file:///a%20b/c%25.tdl"), "/a b/c%.tdl");
  EXPECT_EQ(path_of(uri_of("/x/y_z-1.tdl")), "/x/y_z-1.tdl");
}

}  // namespace
