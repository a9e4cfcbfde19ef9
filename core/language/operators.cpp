#include "core/language/operators.hpp"

namespace terminus::language::operators {

std::vector<OperatorBlock> operator_blocks() {
  return {{sum.type, {sum.signs, sum.weights}},
          {constant.type, {constant.value}},
          {clock.type, {}},
          {mtimes.type, {}},
          {hadamard.type, {}},
          {compare.type, {compare.op}},
          {rdivide.type, {}},
          {solve.type, {}},
          {mrdivide.type, {}},
          {transpose.type, {}},
          {power.type, {power.exponent, power.scalar_only}},
          {concat.type, {concat.layout}},
          {norm.type, {norm.kind}},
          {index.type, {index.elements, index.rows, index.cols}}};
}

}  // namespace terminus::language::operators
