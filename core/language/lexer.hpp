// The lexer: diagram text to tokens. Lexical errors are collected, not thrown,
// so that one bad character does not hide the rest of the file's problems.
#pragma once

#include "core/error.hpp"
#include "core/language/token.hpp"

#include <array>
#include <memory>
#include <string_view>
#include <vector>

namespace terminus::language {

// Tokens of the whole file, ending with end_of_file. Comments run from # (or %) to
// the end of the line; strings are in double quotes; ' is the transpose.
// Stops (with a final end_of_file) once max_errors errors have been collected.
std::vector<Token> tokenize(const std::shared_ptr<const SourceFile>& file, std::vector<Diagnostic>& errors, size_t max_errors = 20);

// The reserved words. 'log' is not one: it starts a log statement and is also the logarithm.
// (editors/vscode/syntaxes/tdl.tmLanguage.json highlights these; a test holds the two together.)
inline constexpr std::array<std::string_view, 6> keywords{"param", "use", "simulate", "subsystem", "end", "as"};
bool is_keyword(const std::string& word);
// Whether a token can end an operand (a name, a number, a closing bracket, a transpose, `end`):
// after one, ' is a transpose and + or - an operator.
bool ends_operand(const Token& t);

}  // namespace terminus::language
