// The syntax tree of a diagram file.
#pragma once

#include "core/source_location.hpp"

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace terminus::language {

struct Expr;
using ExprPtr = std::unique_ptr<Expr>;

struct Expr {
  enum class Kind {
    number,     // 3.5
    string,     // "klu"
    name,       // X, t, kappa
    unary,      // -a  (text: "-" or "+")
    binary,     // a + b, a * b, ... (text: the operator)
    transpose,  // a'
    call,       // f(a, b, k = 1): a block, subsystem, function, or indexing a signal
    field,      // Z.X (text: the field)
    matrix,     // [a, b; c, d] (row_sizes: elements per row)
    range,      // a:b or a:s:b (args: 2 or 3)
    colon,      // a lone ':' inside an index
  };
  Kind kind;
  SourceLocation location;
  size_t begin = 0, end = 0;  // offsets of the expression's text in the file
  double number = 0;
  std::string text;
  std::vector<ExprPtr> args;             // operands, call arguments, matrix elements
  std::vector<std::string> arg_names;    // for calls: "" for a positional argument
  std::vector<SourceLocation> arg_name_locations;
  std::vector<int> row_sizes;            // for matrices
};

struct Definition {
  std::vector<std::string> names;  // X, or X, E for several outputs
  std::vector<SourceLocation> name_locations;
  ExprPtr value;
};

struct ParamDecl {
  std::string name;
  SourceLocation location;
  ExprPtr value;  // null for a subsystem parameter without a default
};

struct LogItem {
  ExprPtr value;
  std::string alias;  // "" when no 'as'
};

struct Setting {
  std::string name;
  SourceLocation location;
  ExprPtr value;
};

struct Use {
  std::string path;
  SourceLocation location;
};

struct Subsystem {
  std::string name;
  SourceLocation location;
  std::vector<std::string> inputs;
  std::vector<SourceLocation> input_locations;
  std::vector<ParamDecl> params;
  std::vector<std::string> outputs;
  std::vector<SourceLocation> output_locations;
  std::vector<Definition> body;
  int end_line = 0;  // the line of its `end` (of the file's end, when it is not closed)
};

struct Program {
  std::shared_ptr<const SourceFile> file;
  std::vector<ParamDecl> params;
  std::vector<Definition> definitions;
  std::vector<LogItem> logs;
  std::vector<Setting> settings;
  std::vector<Use> uses;
  std::vector<Subsystem> subsystems;
};

}  // namespace terminus::language
