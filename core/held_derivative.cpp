#include "core/held_derivative.hpp"

#include <algorithm>

namespace terminus {

void HeldValue::output(const Context& c) { c.out(y_) = c.in(u_); }
void HeldValue::output_derivative(const Context& c, int order) { c.dout(y_, order).setZero(); }
void HeldValue::check_shapes(const ShapeQuery& q) const {
  if (q[u_].sparse) throw ShapeError("der(F, hold = X) holds a dense X only", {u_});
}

void HeldDerivative::output(const Context& c) { c.out(y_) = c.in(f_); }
void HeldDerivative::output_derivative(const Context& c, int order) { c.dout(y_, order) = c.din(f_, order); }
void HeldDerivative::check_shapes(const ShapeQuery& q) const {
  if (q[f_].sparse) throw ShapeError("der(F, hold = X) of a sparse F is not supported; take it of a dense one", {f_});
}

void expand_held_derivatives(Diagram& d, std::vector<Diagnostic>& errors) {
  const int original = d.size();
  for (int p = 0; p < original; ++p) {
    const auto* held = dynamic_cast<const HeldDerivative*>(d.block(p).block.get());
    if (!held || !d.block(p).inputs[0] || !d.block(p).inputs[1]) continue;  // unconnected: the compiler says so
    const SignalRef f = *d.block(p).inputs[0], x = *d.block(p).inputs[1];
    const SourceLocation at = d.block(p).info.location;
    if (x.order != 0) {
      errors.push_back({d.block(p).input_locations[1], "hold = " + d.signal_name(x) + ": hold a signal, not its derivative", {}});
      continue;
    }
    auto add_held_value = [&] {
      BlockInfo held_info = d.block(p).info;
      held_info.label = d.signal_name(x) + " held";
      const int value = d.add(std::make_unique<HeldValue>(), "held", d.fresh_name(d.block(x.block).name + "@held"), held_info);
      d.connect(x, {value, 0}, d.block(p).input_locations[1]);
      return value;
    };
    if (f.block == x.block && f.port == x.port) {  // der(X, hold = X): X held, its derivatives are 0
      d.block(p).inputs[0] = SignalRef{add_held_value(), 0, f.order + held->order()};
      continue;
    }
    const std::vector<char> path = d.between(x, f.block);
    if (!path[static_cast<size_t>(f.block)]) {  // F does not depend on X: der(F, hold = X) is der(F)
      d.block(p).inputs[0] = der(f, held->order());
      continue;
    }
    bool copyable = true;
    for (int b = 0; b < original && copyable; ++b) {
      if (!path[static_cast<size_t>(b)]) continue;
      const DiagramBlock& e = d.block(b);
      std::string why;
      if (e.block->state_count() > 0 || e.block->observes_major_steps()) why = " has state";
      else if (!e.params) why = " is built in C++ and cannot be copied";
      if (why.empty()) continue;
      errors.push_back({at, "der(F, hold = " + d.signal_name(x) + "): " + e.type + " '" + e.info.label + "' between " + d.signal_name(x) +
                                " and " + d.signal_name(f) + why, {"F is copied with X held from X to F; a block on that way must be a function of its inputs"}});
      copyable = false;
    }
    if (!copyable) continue;
    const int value = add_held_value();
    std::vector<int> copy(static_cast<size_t>(original), -1);
    for (int b = 0; b < original; ++b) {
      if (!path[static_cast<size_t>(b)]) continue;
      const std::string type = d.block(b).type, name = d.fresh_name(d.block(b).name + "@held");
      const std::shared_ptr<const Params> params = d.block(b).params;
      copy[static_cast<size_t>(b)] = d.add(type, name, *params, d.block(b).info);
    }
    // The copies read each other where the originals did, X through the held value, and the rest as the originals.
    for (int b = 0; b < original; ++b) {
      if (copy[static_cast<size_t>(b)] < 0) continue;
      for (size_t u = 0; u < d.block(b).inputs.size(); ++u) {
        std::optional<SignalRef> s = d.block(b).inputs[u];
        if (s && s->block == x.block && s->port == x.port) s = SignalRef{value, 0, s->order};
        else if (s && s->block < original && copy[static_cast<size_t>(s->block)] >= 0) s->block = copy[static_cast<size_t>(s->block)];
        DiagramBlock& c = d.block(copy[static_cast<size_t>(b)]);
        c.inputs[u] = s;
        c.input_locations[u] = d.block(b).input_locations[u];
      }
    }
    d.block(p).inputs[0] = der(SignalRef{copy[static_cast<size_t>(f.block)], f.port, f.order}, held->order());
  }
}

}  // namespace terminus
