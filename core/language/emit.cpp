// Blocks and connections. Two simplifications happen as blocks are made: an anonymous
// stateless block identical to an existing one (same type, parameters and inputs) is that
// block, so `sin(3*t)` written twice is computed and differentiated once; and a constant
// scalar factor of a sum's term becomes the term's weight, so `a - gain*S(E)` is one block.
#include "core/language/lowerer.hpp"
#include "core/language/operators.hpp"

#include <algorithm>
#include <cmath>

namespace terminus::language::detail {

int Lowerer::add_block(Scope& s, const std::string& type, const std::string& hint, const Params& params, const Expr& e) {
  if (target_->diagram->size() >= static_cast<int>(options_.max_blocks))
    fail(e.location, "the diagram has more than " + std::to_string(options_.max_blocks) + " blocks");
  BlockInfo info;
  info.location = e.location;
  info.label = hint.empty() ? text_of(e) : hint;
  info.scope = s.path;
  info.call_sites = s.call_sites;
  try {
    return target_->diagram->add_preferring(type, hint.empty() ? "" : s.prefix + hint, s.prefix + type, params, info);
  } catch (const DiagramError& err) {
    for (const auto& d : err.diagnostics()) errors_.push_back(d);
    throw Abort{};
  }
}

void Lowerer::connect(const Value& v, InputRef to, const SourceLocation& where) {
  switch (v.kind) {
    case Value::Kind::signal: target_->diagram->connect(v.signal, to, where); return;
    case Value::Kind::forward: target_->pending.push_back({v, to, where}); return;
    case Value::Kind::multi: fail(where, "this has several outputs (" + output_list(v) + "); pick one, as in name." + v.outputs[0].first);
    case Value::Kind::text: fail(where, "a string cannot be a signal");
    case Value::Kind::poisoned: throw Abort{};
  }
}

std::string Lowerer::output_list(const Value& v) {
  std::string s;
  for (const auto& o : v.outputs) s += (s.empty() ? "" : ", ") + o.first;
  return s;
}

Value Lowerer::block_value(int id) {
  const Block& b = *target_->diagram->block(id).block;
  if (b.output_count() == 1) return Value::of({id, 0, 0});
  Value v;
  v.kind = Value::Kind::multi;
  for (int p = 0; p < b.output_count(); ++p) v.outputs.push_back({b.output_name(p), Value::of({id, p, 0})});
  return v;
}

Value Lowerer::constant_block(Scope& s, const Matrix& m, const std::string& hint, const Expr& e) {
  Value v = operation_on(s, operators::constant.type, hint, Params{{operators::constant.value, m}}, e, {}, {});
  if (m.size() == 1 && v.kind == Value::Kind::signal) target_->scalar_constants[v.signal.block] = m(0, 0);
  return v;
}

// A term of a sum: k*u or u*k with k a constant scalar is u, with k returned in `weight`
// (the sum takes it as the term's weight, so `a - gain*S(E)` is one block, not two).
Value Lowerer::sum_term(const Expr& e, Scope& s, double& weight) {
  weight = 1;
  if (e.kind != Expr::Kind::binary || e.text != "*") return lower(e, s);
  std::vector<Value> values;
  std::vector<SourceLocation> where;
  lower_operands(s, {e.args[0].get(), e.args[1].get()}, values, where);
  for (int side = 0; side < 2; ++side) {
    const Value& k = values[side];
    if (k.kind != Value::Kind::signal || k.signal.order != 0) continue;
    const auto it = target_->scalar_constants.find(k.signal.block);
    const Value& other = values[1 - side];
    if (it == target_->scalar_constants.end() || !std::isfinite(it->second) || other.kind != Value::Kind::signal) continue;
    weight = it->second;
    return other;
  }
  return operation_on(s, operators::mtimes.type, "", {}, e, values, where);
}

// A block with its operands connected in order.
Value Lowerer::operation(Scope& s, const std::string& type, const std::string& hint, const Params& params, const Expr& e,
                const std::vector<const Expr*>& operands) {
  std::vector<Value> values;
  std::vector<SourceLocation> where;
  lower_operands(s, operands, values, where);
  return operation_on(s, type, hint, params, e, values, where);
}

void Lowerer::lower_operands(Scope& s, const std::vector<const Expr*>& operands, std::vector<Value>& values, std::vector<SourceLocation>& where) {
  for (const Expr* o : operands) {
    values.push_back(lower(*o, s));
    where.push_back(o->location);
  }
}

// The block for already lowered inputs: an existing identical one if there is one.
Value Lowerer::operation_on(Scope& s, const std::string& type, const std::string& hint, const Params& params, const Expr& e,
                   const std::vector<Value>& inputs, const std::vector<SourceLocation>& where) {
  std::string key;
  const bool shareable = hint.empty() && std::all_of(inputs.begin(), inputs.end(), [](const Value& v) { return v.kind == Value::Kind::signal; });
  if (shareable) {
    key = type;
    for (const auto& [name, value] : params.values()) {
      key += '\x1f' + name + '=';
      if (auto* text = std::get_if<std::string>(&value)) {
        key += "s" + *text;
      } else {
        const Matrix& m = std::get<Matrix>(value);
        key += "m" + std::to_string(m.rows()) + "x" + std::to_string(m.cols()) + ":";
        key.append(reinterpret_cast<const char*>(m.data()), static_cast<size_t>(m.size()) * sizeof(double));
      }
    }
    for (const Value& v : inputs)
      key += '\x1e' + std::to_string(v.signal.block) + "." + std::to_string(v.signal.port) + "." + std::to_string(v.signal.order);
    if (auto it = target_->shared.find(key); it != target_->shared.end()) return block_value(it->second);
  }
  int id = add_block(s, type, hint, params, e);
  const Block& b = *target_->diagram->block(id).block;
  if (static_cast<int>(inputs.size()) != b.input_count())
    fail(e.args.empty() ? e.location : e.args[0]->location, "'" + type + "' takes " + std::to_string(b.input_count()) + " input" + (b.input_count() == 1 ? "" : "s") + ", " +
                         std::to_string(inputs.size()) + " given");
  for (size_t i = 0; i < inputs.size(); ++i) connect(inputs[i], {id, static_cast<int>(i)}, where[i]);
  if (shareable && b.state_count() == 0 && !b.observes_major_steps()) target_->shared[key] = id;
  return block_value(id);
}

}  // namespace terminus::language::detail
