// The language's own functions (not blocks of the registry): their names, calls and meaning,
// for the compiler's suggestions, the language server's completion and hover, and the grammar.
#pragma once

#include <array>
#include <string_view>

namespace terminus::language {

struct Builtin {
  std::string_view name;
  std::string_view signature;
  std::string_view summary;
};

inline constexpr std::array<Builtin, 9> builtins{{
    {"der", "der(X, n = 1, hold = Y)", "the exact n-th time derivative of X, from the blocks' own rules; with hold, the partial one with Y fixed"},
    {"jacobian", "jacobian(F, X)", "d vec(F) / d vec(X), exact, from the blocks' own rules"},
    {"eye", "eye(n, m = n)", "the n-by-m identity, a constant"},
    {"zeros", "zeros(n, m = n)", "an n-by-m matrix of zeros, a constant"},
    {"ones", "ones(n, m = n)", "an n-by-m matrix of ones, a constant"},
    {"rows", "rows(X)", "X's number of rows, a constant"},
    {"cols", "cols(X)", "X's number of columns, a constant"},
    {"numel", "numel(X)", "X's number of elements, a constant"},
    {"size", "size(X)", "X's shape [rows, cols], a constant; reshape(u, size(X)) takes X's shape"},
}};

// The built-in of that name, or nullptr.
inline const Builtin* find_builtin(std::string_view name) {
  for (const auto& b : builtins)
    if (b.name == name) return &b;
  return nullptr;
}

}  // namespace terminus::language
