// Names: definitions in any order, forward references for feedback, and their resolution
// once everything is lowered.
#include "core/language/lowerer.hpp"
#include "core/language/operators.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace terminus::language::detail {

void Lowerer::define_all(Scope& s, const std::vector<Definition>& defs) {
  for (const auto& d : defs) {
    for (size_t i = 0; i < d.names.size(); ++i) {
      const std::string& n = d.names[i];
      if (s.definitions.count(n) || s.inputs.count(n))
        error(d.name_locations[i], "'" + n + "' is defined twice");
      else if (s.param_decls.count(n))
        error(d.name_locations[i], "'" + n + "' is already a parameter");
      else if (n == "t")
        error(d.name_locations[i], "'t' is the simulation time and cannot be redefined");
      else
        s.definitions[n] = &d;
    }
  }
}

// Lowers every definition of a scope; a name that is only an alias of itself
// (x = x, or a = b with b = a) is reported here, since no block would ever see it.
void Lowerer::lower_definitions(Scope& s, const std::vector<Definition>& defs) {
  for (const auto& d : defs)
    for (const auto& n : d.names)
      if (auto it = s.definitions.find(n); it != s.definitions.end() && it->second == &d) lower_name(s, n);
  for (const auto& d : defs)
    for (size_t i = 0; i < d.names.size(); ++i) {
      auto it = s.values.find(d.names[i]);
      if (it == s.values.end() || it->second.kind != Value::Kind::forward) continue;
      try {
        it->second = resolve(it->second);
      } catch (const Abort&) {
        it->second = Value::poison();
      }
    }
  if (!options_.record_names || !network_ || target_ != network_) return;
  for (const auto& d : defs)
    for (size_t i = 0; i < d.names.size(); ++i)
      if (auto it = s.values.find(d.names[i]); it != s.values.end() && it->second.kind == Value::Kind::signal)
        names_.push_back({d.names[i], d.name_locations[i], s.prefix, it->second.signal});
}

Value Lowerer::lower_name(Scope& s, const std::string& name) {
  if (auto it = s.values.find(name); it != s.values.end()) return it->second;
  const Definition* d = s.definitions.at(name);
  if (s.in_progress.count(name)) {
    Value f;
    f.kind = Value::Kind::forward;
    f.scope = &s;
    f.name = name;
    f.location = d->name_locations[0];
    return f;
  }
  for (const auto& n : d->names) s.in_progress.insert(n);
  Value v;
  try {
    // A definition of several names (X, E, J = znn(...)) names what it makes after its first,
    // so that a subsystem instance's blocks are keyed by the user's name (X/J), not by a
    // number that moves when a line is added above it.
    v = lower(*d->value, s, d->names.size() == 1 ? name : d->names[0]);
    if (d->names.size() > 1) {
      if (v.kind != Value::Kind::multi)
        fail(d->name_locations[1], "the right-hand side has one output, but " + std::to_string(d->names.size()) + " names are given");
      if (v.outputs.size() != d->names.size())
        fail(d->name_locations[0], std::to_string(d->names.size()) + " names for " + std::to_string(v.outputs.size()) +
                                       " outputs (" + output_list(v) + ")");
      for (size_t i = 0; i < d->names.size(); ++i) s.values[d->names[i]] = v.outputs[i].second;
    } else {
      s.values[name] = v;
    }
  } catch (const Abort&) {
    for (const auto& n : d->names) s.values[n] = Value::poison();
  }
  for (const auto& n : d->names) s.in_progress.erase(n);
  return s.values[name];
}

std::vector<std::string> Lowerer::known_names(const Scope& s) {
  std::vector<std::string> names{"t", "pi", "inf"};
  const size_t first_definition = names.size();
  for (const auto& [n, d] : s.definitions) names.push_back(n);
  std::sort(names.begin() + static_cast<std::ptrdiff_t>(first_definition), names.end());
  for (const auto& [n, v] : s.inputs) names.push_back(n);
  for (const auto& [n, d] : s.param_decls) names.push_back(n);
  for (const auto& [n, v] : s.params) names.push_back(n);
  return names;
}

Value Lowerer::resolve_name(Scope& s, const Expr& e) {
  const std::string& n = e.text;
  if (auto it = s.inputs.find(n); it != s.inputs.end()) {
    if (target_->constant_only) fail(e.location, "'" + n + "' is a signal; parameters must be constants");
    return it->second;
  }
  if (s.definitions.count(n)) {
    if (target_->constant_only)
      fail(e.location, "'" + n + "' is a signal; parameters must be constants (numbers, params, eye, zeros, ...)");
    return lower_name(s, n);
  }
  if (s.param_decls.count(n) || s.params.count(n)) {
    auto value = param_value(s, n, e.location);
    if (!value) throw Abort{};
    if (auto* text = std::get_if<std::string>(&*value)) {
      Value v;
      v.kind = Value::Kind::text;
      v.text = *text;
      return v;
    }
    auto key = std::make_pair(static_cast<const Scope*>(&s), n);
    if (auto it = target_->param_blocks.find(key); it != target_->param_blocks.end()) return Value::of({it->second, 0, 0});
    Value v = constant_block(s, std::get<Matrix>(*value), n, e);
    target_->param_blocks[key] = v.signal.block;
    return v;
  }
  if (n == "t") {
    if (target_->constant_only) fail(e.location, "parameters must be constants, but 't' is the simulation time");
    if (target_->clock < 0) {
      BlockInfo info;
      info.label = "t";
      target_->clock = target_->diagram->add(operators::clock.type, "t", {}, info);
    }
    return Value::of({target_->clock, 0, 0});
  }
  if (n == "pi") return constant_block(s, Matrix::Constant(1, 1, M_PI), "", e);
  if (n == "inf" || n == "Inf") return constant_block(s, Matrix::Constant(1, 1, std::numeric_limits<double>::infinity()), "", e);
  std::string hint = closest_match(n, known_names(s));
  misspelt(e.location, "unknown name '" + n + "'", hint);
}

// Follows forward references to what they name; meeting a name twice is a cycle of
// definitions with no block in between (x = x, a = b with b = a, y = y.out).
Value Lowerer::resolve(Value v) {
  std::set<std::pair<const Scope*, std::string>> seen;
  while (v.kind == Value::Kind::forward) {
    if (!seen.insert({v.scope, v.name}).second)
      fail(v.location, "'" + v.name + "' is defined in terms of itself, with no block in between",
           {"a definition like x = x, or a loop of plain names"});
    Value target = v.scope->values.count(v.name) ? v.scope->values[v.name] : Value::poison();
    for (const auto& f : v.fields) target = pick(target, f, v.location);
    v = derivative(target, v.order, v.location, *this);
  }
  return v;
}

void Lowerer::resolve_pending(Target& t) {
  for (const auto& p : t.pending) {
    try {
      connect(resolve(p.forward), p.to, p.where);
    } catch (const Abort&) {
    }
  }
  t.pending.clear();
}

// Connects the forward references whose names are defined by now (a size asked of a signal
// that reads one), leaving the others for resolve_pending().
void Lowerer::resolve_ready_pending(Target& t) {
  Into target(*this, &t);
  std::vector<Target::Pending> waiting;
  for (auto& p : t.pending) {
    bool ready = true;
    std::set<std::pair<const Scope*, std::string>> seen;
    for (Value v = p.forward; ready && v.kind == Value::Kind::forward;) {
      ready = v.scope->values.count(v.name) && seen.insert({v.scope, v.name}).second;
      if (ready) v = v.scope->values[v.name];
    }
    if (!ready) {
      waiting.push_back(std::move(p));
      continue;
    }
    try {
      connect(resolve(p.forward), p.to, p.where);
    } catch (const Abort&) {
    }
  }
  t.pending = std::move(waiting);
}

}  // namespace terminus::language::detail
