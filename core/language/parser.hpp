// The parser: tokens to a Program. Syntax errors are collected (up to a limit) and
// parsing resumes at the next line, so independent mistakes are all reported.
#pragma once

#include "core/error.hpp"
#include "core/language/ast.hpp"

#include <memory>
#include <vector>

namespace terminus::language {

struct ParseLimits {
  size_t max_file_bytes = 4 << 20;  // 4 MiB
  int max_nesting = 256;            // nested parentheses count two each, unary operators one
  int max_operands = 10000;         // operators in one chain (a + b + ...)
  size_t max_errors = 20;
};

// Parses a whole file. Errors (lexical and syntactic) are appended to `errors`;
// the returned Program holds what could be parsed.
Program parse(const std::shared_ptr<const SourceFile>& file, std::vector<Diagnostic>& errors,
              const ParseLimits& limits = {});

// Parses a file holding one expression (a --set value); null with errors if it is not one.
ExprPtr parse_expression(const std::shared_ptr<const SourceFile>& file, std::vector<Diagnostic>& errors);

}  // namespace terminus::language
