// A dense LU in generated code (core/codegen/emitter.hpp, `terminus generate`): the LU that
// make_dense_lu() picks for the order, on the generated model's buffers, judged singular by the
// same rule (kernels/lu_condition.hpp), so that the model and the engine give the same
// bits and stop at the same matrix. For solve, B / M and inv.
#pragma once

#include "core/codegen/emitter.hpp"

#include <optional>
#include <string>

namespace terminus {

class DenseLuCode {
 public:
  // Declares the factorisation, a member of the model; nullopt for an order generated code
  // has no LU for (the blocked LU's, from 256).
  static std::optional<DenseLuCode> make(Emitter& g, Index n, double rcond_min, const std::string& stem = "lu");
  // Factors the n x n matrix at m; a singular one is the block's fault.
  void factor(Emitter& g, const std::string& m) const;
  // x = M \ rhs for n x cols buffers, distinct.
  void solve(Emitter& g, const std::string& rhs, const std::string& x, Index cols) const;

 private:
  DenseLuCode(std::string name, Index n, bool fixed, double rcond_min) : name_(std::move(name)), n_(n), fixed_(fixed), rcond_min_(rcond_min) {}
  std::string name_;
  Index n_;
  bool fixed_;
  double rcond_min_;
};

}  // namespace terminus
