// Write access to a Context's wiring, for the compiler and the implicit solvers' tangent
// contexts: which signals a block reads and writes, at which derivative order.
#pragma once

#include "core/block.hpp"

#include <algorithm>
#include <vector>

namespace terminus {

class ContextWiring {
 public:
  explicit ContextWiring(Context& c) : c_(c) {}
  void point(const EvaluationPoint* p) { c_.point_ = p; }
  void options(const CompileOptions* o) { c_.options_ = o; }
  void inputs(int ports) {
    c_.inputs_.assign(static_cast<size_t>(ports) * c_.input_stride_, nullptr);
    c_.input_zero_.assign(c_.inputs_.size(), 0);
  }
  void input(int port, int order, const Signal* s, bool zero) {
    if (order >= c_.input_stride_) {
      widen(c_.inputs_, c_.input_stride_, order + 1);
      widen(c_.input_zero_, c_.input_stride_, order + 1);
      c_.input_stride_ = order + 1;
    }
    c_.inputs_[port * c_.input_stride_ + order] = s;
    c_.input_zero_[port * c_.input_stride_ + order] = zero;
  }
  void outputs(int ports) {
    c_.outputs_.assign(static_cast<size_t>(ports) * c_.output_stride_, nullptr);
    c_.output_orders_.assign(ports, 0);
  }
  void output(int port, int order, Signal* s) {
    if (order >= c_.output_stride_) {
      widen(c_.outputs_, c_.output_stride_, order + 1);
      c_.output_stride_ = order + 1;
    }
    c_.outputs_[port * c_.output_stride_ + order] = s;
    c_.output_orders_[port] = std::max(c_.output_orders_[port], order + 1);
  }
  // The signals the context's input slots read (nullptr for a slot not wired).
  const std::vector<const Signal*>& input_signals() const { return c_.inputs_; }
  void state(Index offset, Shape s) { c_.states_.push_back({offset, s.rows, s.cols}); }
  void states_like(const Context& other) { c_.states_ = other.states_; }

 private:
  // Re-lays a [port * stride + order] table out with a larger stride.
  template <class T>
  static void widen(std::vector<T>& table, int stride, int new_stride) {
    const size_t ports = table.size() / stride;
    std::vector<T> wider(ports * new_stride, T{});
    for (size_t p = 0; p < ports; ++p) std::copy_n(table.begin() + p * stride, stride, wider.begin() + p * new_stride);
    table.swap(wider);
  }

  Context& c_;
};

}  // namespace terminus
