// Operators, matrix literals, fields and der(): each operator lowers to the block the
// operator table (operators.hpp) names.
#include "core/held_derivative.hpp"
#include "core/signal_jacobian.hpp"
#include "core/language/lowerer.hpp"
#include "core/language/operators.hpp"

#include <cmath>

namespace terminus::language::detail {

Value Lowerer::lower(const Expr& e, Scope& s, const std::string& hint) {
  if (++depth_ > 10000) {
    --depth_;
    fail(e.location, "expression nested too deeply");
  }
  struct Leave {
    int& d;
    ~Leave() { --d; }
  } leave{depth_};
  switch (e.kind) {
    case Expr::Kind::number: return constant_block(s, Matrix::Constant(1, 1, e.number), hint, e);
    case Expr::Kind::string: {
      Value v;
      v.kind = Value::Kind::text;
      v.text = e.text;
      return v;
    }
    case Expr::Kind::name: return resolve_name(s, e);
    case Expr::Kind::unary:
      if (e.text == "+") return lower(*e.args[0], s, hint);
      return operation(s, operators::sum.type, hint, Params{{operators::sum.signs, std::string("-")}}, e, {e.args[0].get()});
    case Expr::Kind::binary: return binary(e, s, hint);
    case Expr::Kind::transpose: return operation(s, operators::transpose.type, hint, {}, e, {e.args[0].get()});
    case Expr::Kind::call: return call(e, s, hint);
    case Expr::Kind::field: return field(e, s);
    case Expr::Kind::matrix: return matrix(e, s, hint);
    case Expr::Kind::range: return constant_block(s, range(e, s), hint, e);
    case Expr::Kind::colon: fail(e.location, "':' alone selects everything, and belongs inside an index: X(:, 1)");
  }
  fail(e.location, "unsupported expression");
}

Value Lowerer::binary(const Expr& e, Scope& s, const std::string& hint) {
  const std::string& op = e.text;
  if (op == "+" || op == "-") {
    // a + b - c is one sum block with signs "++-"
    std::vector<const Expr*> terms;
    std::string signs;
    const Expr* left = &e;
    std::vector<std::pair<const Expr*, char>> reversed;
    while (left->kind == Expr::Kind::binary && (left->text == "+" || left->text == "-")) {
      reversed.push_back({left->args[1].get(), left->text[0]});
      left = left->args[0].get();
      if (reversed.size() > 10000) break;
    }
    terms.push_back(left);
    signs += '+';
    for (auto it = reversed.rbegin(); it != reversed.rend(); ++it) {
      terms.push_back(it->first);
      signs += it->second;
    }
    std::vector<Value> values;
    std::vector<SourceLocation> where;
    Matrix weights(1, static_cast<Index>(terms.size()));
    for (size_t i = 0; i < terms.size(); ++i) {
      values.push_back(sum_term(*terms[i], s, weights(0, static_cast<Index>(i))));
      where.push_back(terms[i]->location);
    }
    Params params{{operators::sum.signs, signs}};
    if ((weights.array() != 1.0).any()) params.set(operators::sum.weights, weights);
    return operation_on(s, operators::sum.type, hint, params, e, values, where);
  }
  const Expr* a = e.args[0].get();
  const Expr* b = e.args[1].get();
  if (op == "*") return operation(s, operators::mtimes.type, hint, {}, e, {a, b});
  if (op == "<" || op == "<=" || op == ">" || op == ">=" || op == "==" || op == "~=")
    return operation(s, operators::compare.type, hint, Params{{operators::compare.op, op}}, e, {a, b});
  if (op == ".*") return operation(s, operators::hadamard.type, hint, {}, e, {a, b});
  if (op == "./") return operation(s, operators::rdivide.type, hint, {}, e, {a, b});
  if (op == "\\") return operation(s, operators::solve.type, hint, {}, e, {a, b});
  if (op == "/") return operation(s, operators::mrdivide.type, hint, {}, e, {a, b});
  if (op == ".^") {
    Matrix p = constant_matrix(*b, s, "the exponent of .^");
    if (p.size() != 1) fail(b->location, "the exponent of .^ must be a scalar constant");
    return operation(s, operators::power.type, hint, Params{{operators::power.exponent, p}}, e, {a});
  }
  if (op == "^") {
    // A whole exponent multiplies (square matrices or scalars); any other exponent needs a scalar base.
    Matrix p = constant_matrix(*b, s, "the exponent of ^");
    if (p.size() != 1) fail(b->location, "the exponent of ^ must be a scalar constant");
    const double q = p(0, 0);
    if (!(q >= 1 && q <= 64 && q == std::floor(q)))
      return operation(s, operators::power.type, hint, Params{{operators::power.exponent, p}, {operators::power.scalar_only, Matrix::Constant(1, 1, 1.0)}}, e, {a});
    const long n = static_cast<long>(q);
    if (n == 1) return lower(*a, s, hint);
    Value base = lower(*a, s);
    Value product = base;
    for (long i = 1; i < n; ++i) {
      int id = add_block(s, operators::mtimes.type, i == n - 1 ? hint : "", {}, e);
      connect(product, {id, 0}, a->location);
      connect(base, {id, 1}, a->location);
      product = Value::of({id, 0, 0});
    }
    return product;
  }
  fail(e.location, "unknown operator '" + op + "'");
}

Value Lowerer::matrix(const Expr& e, Scope& s, const std::string& hint) {
  if (e.args.empty()) return constant_block(s, Matrix(0, 0), hint, e);
  if (e.args.size() == 1) return lower(*e.args[0], s, hint);
  Matrix layout(1, static_cast<Index>(e.row_sizes.size()));
  for (size_t i = 0; i < e.row_sizes.size(); ++i) layout(0, static_cast<Index>(i)) = e.row_sizes[i];
  std::vector<const Expr*> elements;
  for (const auto& a : e.args) elements.push_back(a.get());
  return operation(s, operators::concat.type, hint, Params{{operators::concat.layout, layout}}, e, elements);
}

Value Lowerer::field(const Expr& e, Scope& s) {
  Value base = lower(*e.args[0], s);
  return pick(base, e.text, e.location);
}

Value Lowerer::pick(const Value& base, const std::string& field, const SourceLocation& where) {
  if (base.kind == Value::Kind::forward) {
    Value f = base;
    if (f.order > 0) fail(where, "take the output first, then der: der(X." + field + ")");
    f.fields.push_back(field);
    return f;
  }
  if (base.kind == Value::Kind::poisoned) throw Abort{};
  if (base.kind != Value::Kind::multi) fail(where, "'." + field + "': this signal has only one output");
  for (const auto& [name, v] : base.outputs)
    if (name == field) return v;
  std::vector<std::string> names;
  for (const auto& o : base.outputs) names.push_back(o.first);
  std::string hint = closest_match(field, names);
  misspelt(where, "no output '" + field + "'; the outputs are " + output_list(base), hint);
}

Value Lowerer::derivative(Value v, int n, const SourceLocation& where, Lowerer& self) {
  switch (v.kind) {
    case Value::Kind::signal: v.signal.order += n; return v;
    case Value::Kind::forward: v.order += n; return v;
    case Value::Kind::multi: self.fail(where, "der() of something with several outputs (" + output_list(v) + "); pick one first");
    case Value::Kind::text: self.fail(where, "der() of a string");
    case Value::Kind::poisoned: throw Abort{};
  }
  throw Abort{};
}

Value Lowerer::held_derivative(Scope& s, const std::string& hint, const Expr& e, const Expr& f, const Expr& held, int n) {
  return core_block(s, hint, e, std::make_unique<HeldDerivative>(n), "der_hold", {&f, &held});
}

Value Lowerer::jacobian(Scope& s, const std::string& hint, const Expr& e, const Expr& f, const Expr& x) {
  return core_block(s, hint, e, std::make_unique<SignalJacobian>(), "jacobian", {&f, &x});
}

Value Lowerer::size_of(Scope& s, const std::string& f, const std::string& hint, const Expr& e, const Expr& x) {
  // X is a signal of the network, even inside a constant (eye(rows(X))): lowered there.
  Value v;
  {
    Into network(*this, network_);
    v = lower(x, s);
  }
  std::optional<Shape> shape;
  resolve_ready_pending(*network_);
  if (v.kind == Value::Kind::signal) shape = network_->diagram->shape_so_far(v.signal);
  if (v.kind == Value::Kind::multi) fail(x.location, f + "() of something with several outputs (" + output_list(v) + "); pick one first");
  if (!shape)
    fail(x.location, f + "(" + text_of(x) + "): its shape is not known here: it depends on a signal defined later, or on itself",
         {"a size is a constant, read off the blocks above it while the diagram is built; reshape(u, size(X)) takes X's shape however it is defined"});
  Matrix m(1, 1);
  if (f == "rows") m(0, 0) = static_cast<double>(shape->rows);
  else if (f == "cols") m(0, 0) = static_cast<double>(shape->cols);
  else if (f == "numel") m(0, 0) = static_cast<double>(shape->size());
  else m = (Matrix(1, 2) << static_cast<double>(shape->rows), static_cast<double>(shape->cols)).finished();
  return constant_block(s, m, hint, e);
}

// A block of the language itself (not of the registry), named after what it defines.
Value Lowerer::core_block(Scope& s, const std::string& hint, const Expr& e, std::unique_ptr<Block> block, const std::string& type,
                          const std::vector<const Expr*>& operands) {
  if (target_->constant_only) fail(e.location, type + "() is not a constant");
  std::vector<Value> inputs;
  std::vector<SourceLocation> where;
  lower_operands(s, operands, inputs, where);
  for (const Value& v : inputs)
    if (v.kind == Value::Kind::multi) fail(e.location, "an argument has several outputs (" + output_list(v) + "); pick one first");
  BlockInfo info;
  info.location = e.location;
  info.label = hint.empty() ? text_of(e) : hint;
  info.scope = s.path;
  info.call_sites = s.call_sites;
  Diagram& d = *target_->diagram;
  const std::string wanted = s.prefix + hint;
  const int id = d.add(std::move(block), type, !hint.empty() && d.find(wanted) < 0 ? wanted : d.fresh_name(s.prefix + type), info);
  for (size_t i = 0; i < inputs.size(); ++i) connect(inputs[i], {id, static_cast<int>(i)}, where[i]);
  return block_value(id);
}

}  // namespace terminus::language::detail
