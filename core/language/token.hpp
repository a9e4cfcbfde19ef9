// Tokens of the diagram language.
#pragma once

#include <string>

namespace terminus::language {

enum class TokenKind {
  identifier, number, string, keyword,
  plus, minus, star, slash, backslash, caret,
  dot_star, dot_slash, dot_caret, apostrophe, dot_apostrophe,
  left_paren, right_paren, left_bracket, right_bracket,
  comma, semicolon, equals, dot, arrow, colon,
  relational,  // <, <=, >, >=, ==, ~= (the spelling in text)
  newline, end_of_file
};

struct Token {
  TokenKind kind = TokenKind::end_of_file;
  std::string text;     // identifier, keyword, string contents, or the operator's spelling
  double number = 0;
  int line = 1, column = 1;
  size_t offset = 0, length = 0;  // in the file's text
  bool space_before = false;      // separates elements inside [ ] as in MATLAB
  bool space_after = false;
};

const char* describe(TokenKind k);  // "')'", "a number", "end of line", ...

}  // namespace terminus::language
