// One open diagram file as the language server knows it: the compiler's analysis of its text
// (core/language/front_end.hpp) and, from the parsed programs, every name the file and the files
// it uses define, with each place it is used. Names are resolved by the language's scopes: a
// file's top level (its params and definitions) and each subsystem (its inputs, parameters and
// body); subsystems are global, across `use`.
#pragma once

#include "core/compiled_diagram.hpp"
#include "core/language/front_end.hpp"

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace terminus::lsp {

enum class SymbolKind { param, signal, subsystem, input, subsystem_param };

struct Symbol {
  SymbolKind kind;
  std::string name;
  SourceLocation where;                     // where it is defined
  std::string container;                    // its subsystem, "" at a file's top level
  const language::Expr* value = nullptr;    // a definition's right-hand side, a param's value
  const language::Subsystem* subsystem = nullptr;  // for a subsystem
};

// A use of a symbol (its definition is one too), or a name the registry documents: a block's
// type or parameter (`gain` in `integrator(u, gain = 2)`), a built-in, a setting.
struct Occurrence {
  SourceLocation where;
  int symbol = -1;            // into symbols(), or -1
  std::string block;          // the block type named, or whose parameter is named
  std::string block_param;    // the parameter's name
  std::string builtin, setting, solver;
};

// A call being written: the callee and the argument the cursor is in, for signature help
// and a block's parameter names in completion.
struct CallContext {
  std::string callee;
  int argument = 0;  // 0-based, counting commas
};

class Document {
 public:
  Document(std::string path, std::string text, const language::LoadOptions& options);

  const std::string& path() const { return path_; }
  const std::string& text() const { return text_; }
  const std::vector<Diagnostic>& diagnostics() const { return diagnostics_; }
  const std::vector<Symbol>& symbols() const { return symbols_; }
  const std::vector<Occurrence>& occurrences() const { return occurrences_; }
  const std::deque<language::Program>& programs() const { return analysis_.programs; }

  // The occurrence under a 1-based line and byte column of `file` (this document's path by default).
  const Occurrence* at(int line, int column, const std::string& file = "") const;
  // Every occurrence of a symbol, its definition first.
  std::vector<SourceLocation> references(int symbol) const;
  // The symbols visible at a line of this file: the subsystem's there, else the top level's.
  std::vector<int> in_scope(int line) const;
  // "2x2", "100x100 sparse", one per instance ("X/: 2x2"), for a signal; "" where unknown.
  std::string shapes(int symbol) const;
  // A top-level param's value after overrides ("5", "[0 0; 0 0]", "\"fro\"", "100x100"); "" where unknown.
  std::string param_value(const std::string& name) const;
  // The block type (or subsystem) a definition's value is a call of; "" for an expression.
  static std::string callee(const language::Expr* value);
  // Of the file's text before a 1-based line and column: the innermost open call, if any.
  std::optional<CallContext> call_at(int line, int column) const;
  // A line's text before a 1-based column (to the line's end at most).
  std::string text_before(int line, int column) const;

 private:
  struct Scope {
    std::map<std::string, int> names;
  };
  void index_program(const language::Program& p, bool top_level);
  void index_subsystem(const language::Subsystem& s);
  void walk(const language::Expr& e, const Scope& scope, bool callee = false);
  int add(Symbol s);
  size_t offset_of(int line, int column) const;

  std::string path_, text_;
  language::DiagramAnalysis analysis_;
  std::unique_ptr<CompiledDiagram> compiled_;
  std::vector<Diagnostic> diagnostics_;
  std::vector<Symbol> symbols_;
  std::vector<Occurrence> occurrences_;
  std::map<std::string, int> subsystems_;
  std::map<std::pair<std::string, std::string>, int> subsystem_params_;  // (subsystem, parameter)
  struct Span {
    int first_line, last_line, symbol;  // of this file, for in_scope()
  };
  std::vector<Span> subsystem_spans_;
  std::vector<int> top_level_;
};

// The same place in a file: the same file name, line and column.
bool same_place(const SourceLocation& a, const SourceLocation& b);

}  // namespace terminus::lsp
