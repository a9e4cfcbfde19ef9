// Write access to a Context's wiring, for the compiler and the implicit solvers' tangent
// contexts: which signals a block reads and writes, at which derivative order.
#pragma once

#include "core/block.hpp"

namespace terminus {

class ContextWiring {
 public:
  explicit ContextWiring(Context& c) : c_(c) {}
  void point(const EvaluationPoint* p) { c_.point_ = p; }
  void inputs(int ports) {
    c_.inputs_.resize(ports);
    c_.input_zero_.resize(ports);
  }
  void input(int port, int order, const Signal* s, bool zero) {
    auto& v = c_.inputs_[port];
    auto& z = c_.input_zero_[port];
    if (static_cast<int>(v.size()) <= order) {
      v.resize(order + 1, nullptr);
      z.resize(order + 1, 0);
    }
    v[order] = s;
    z[order] = zero;
  }
  void outputs(int ports) { c_.outputs_.resize(ports); }
  void output(int port, int order, Signal* s) {
    auto& v = c_.outputs_[port];
    if (static_cast<int>(v.size()) <= order) v.resize(order + 1, nullptr);
    v[order] = s;
  }
  void state(Index offset, Shape s) { c_.states_.push_back({offset, s.rows, s.cols}); }
  void states_like(const Context& other) { c_.states_ = other.states_; }

 private:
  Context& c_;
};

}  // namespace terminus
