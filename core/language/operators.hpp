// The blocks that the language's operators and built-in forms lower to, and the parameters
// the front end gives them. This is the one place in core/ that names a block type or a
// block parameter; `operator_blocks()` lists every row, and a test checks each against the
// block registry, so renaming a block or a parameter in blocks/ fails a test, not a user's run.
#pragma once

#include <string>
#include <vector>

namespace terminus::language::operators {

// a + b - c, -a: one sum with a sign per term, and a weight per term where a constant scalar
// factor was folded in (a - k*b)
inline constexpr struct {
  const char* type = "sum";
  const char* signs = "signs";
  const char* weights = "weights";
} sum;
// numbers, matrix literals, ranges, eye/zeros/ones, parameters
inline constexpr struct {
  const char* type = "constant";
  const char* value = "value";
} constant;
// t
inline constexpr struct { const char* type = "clock"; } clock;
// a * b, and a ^ n for a whole n by repeated products
inline constexpr struct { const char* type = "mtimes"; } mtimes;
// a .* b
inline constexpr struct { const char* type = "hadamard"; } hadamard;
// a < b, a <= b, a > b, a >= b, a == b, a ~= b: 1 or 0 (the block's `op` is the operator's spelling)
inline constexpr struct {
  const char* type = "compare";
  const char* op = "op";
} compare;
// a ./ b
inline constexpr struct { const char* type = "rdivide"; } rdivide;
// M \ B
inline constexpr struct { const char* type = "solve"; } solve;
// B / M
inline constexpr struct { const char* type = "mrdivide"; } mrdivide;
// a'
inline constexpr struct { const char* type = "transpose"; } transpose;
// a .^ p, and a ^ p for a scalar a and any other p
inline constexpr struct {
  const char* type = "power";
  const char* exponent = "p";
  const char* scalar_only = "scalar";
} power;
// [a, b; c, d]
inline constexpr struct {
  const char* type = "concat";
  const char* layout = "layout";
} concat;
// norm(x, kind)
inline constexpr struct {
  const char* type = "norm";
  const char* kind = "type";
  const char* two = "2";
  const char* infinity = "inf";
} norm;
// x(i), x(i, j), x(:, j)
inline constexpr struct {
  const char* type = "index";
  const char* elements = "elements";
  const char* rows = "rows";
  const char* cols = "cols";
} index;

struct OperatorBlock {
  std::string type;
  std::vector<std::string> params;
};
// Every row above, for the test against the registry.
std::vector<OperatorBlock> operator_blocks();

}  // namespace terminus::language::operators
