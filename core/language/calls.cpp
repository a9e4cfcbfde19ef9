// Calls: a block of the registry (positional arguments past its inputs are its parameters
// in documented order), a built-in (der, jacobian, eye, zeros, ones, norm, rows, cols, numel,
// size), indexing, and a
// subsystem instance with its own scope.
#include "core/language/builtins.hpp"
#include "core/language/lowerer.hpp"
#include "core/language/operators.hpp"
#include "core/registry.hpp"

#include <filesystem>

namespace terminus::language::detail {

void Lowerer::add_subsystems(const Program& program) {
  for (const auto& s : program.subsystems) {
    if (subsystems_.count(s.name)) {
      errors_.push_back({s.location, "subsystem '" + s.name + "' is defined twice", {}});
      continue;
    }
    if (BlockRegistry::instance().has(s.name))
      errors_.push_back({s.location, "subsystem '" + s.name + "' has the name of a block type", {}});
    subsystems_[s.name] = {&s};
  }
}

Value Lowerer::call(const Expr& e, Scope& s, const std::string& hint) {
  const Expr& callee = *e.args[0];
  if (callee.kind != Expr::Kind::name) fail(callee.location, "only names can be called or indexed");
  const std::string& f = callee.text;
  std::vector<const Expr*> positional;
  std::vector<std::pair<std::string, const Expr*>> named;
  std::vector<SourceLocation> named_at;
  for (size_t i = 1; i < e.args.size(); ++i) {
    if (e.arg_names[i].empty()) {
      positional.push_back(e.args[i].get());
    } else {
      for (const auto& [n, x] : named)
        if (n == e.arg_names[i]) fail(e.arg_name_locations[i], "argument '" + n + "' is given twice");
      named.push_back({e.arg_names[i], e.args[i].get()});
      named_at.push_back(e.arg_name_locations[i]);
    }
  }
  // A signal, an input or a parameter followed by parentheses is indexing.
  if (s.inputs.count(f) || s.definitions.count(f) || s.param_decls.count(f)) {
    if (!named.empty()) fail(named_at[0], "an index takes no named arguments");
    return index(e, s, hint, positional);
  }
  auto no_named = [&] {
    if (!named.empty()) fail(named_at[0], "'" + f + "' takes no named arguments");
  };
  auto arity = [&](size_t low, size_t high) {
    if (positional.size() < low || positional.size() > high)
      fail(callee.location, "'" + f + "' takes " + (low == high ? std::to_string(low) : std::to_string(low) + " to " + std::to_string(high)) +
                                " argument" + (high == 1 ? "" : "s") + ", " + std::to_string(positional.size()) + " given");
  };
  if (f == "der") {
    for (size_t i = 0; i < named.size(); ++i)
      if (named[i].first != "hold") fail(named_at[i], "der takes one named argument, hold (der(F, hold = X))");
    arity(1, 2);
    int n = positional.size() == 2 ? static_cast<int>(constant_integer(*positional[1], s, "the order of der", 1, 16)) : 1;
    if (named.empty()) return derivative(lower(*positional[0], s), n, e.location, *this);
    return held_derivative(s, hint, e, *positional[0], *named[0].second, n);
  }
  // reshape(u, size(X)): X's shape, inferred, so a subsystem is shape-generic.
  if (f == "reshape" && positional.size() == 2 && named.empty() && positional[1]->kind == Expr::Kind::call &&
      positional[1]->args[0]->kind == Expr::Kind::name && positional[1]->args[0]->text == "size") {
    const Expr& size = *positional[1];
    if (size.args.size() != 2 || !size.arg_names[1].empty()) fail(size.location, "size takes one signal here: reshape(u, size(X))");
    return operation(s, "reshape_as", hint, {}, e, {positional[0], size.args[1].get()});
  }
  if ((f == "rows" || f == "cols" || f == "numel" || f == "size") && !BlockRegistry::instance().has(f)) {
    no_named();
    arity(1, 1);
    return size_of(s, f, hint, e, *positional[0]);
  }
  if (f == "jacobian") {
    no_named();
    arity(2, 2);
    return jacobian(s, hint, e, *positional[0], *positional[1]);
  }
  if (f == "eye" || f == "zeros" || f == "ones") {
    no_named();
    arity(1, 2);
    long rows = constant_integer(*positional[0], s, "a dimension", 0, 10000000);
    long cols = positional.size() == 2 ? constant_integer(*positional[1], s, "a dimension", 0, 10000000) : rows;
    if (static_cast<double>(rows) * static_cast<double>(cols) > options_.max_matrix_elements)
      fail(e.location, "matrix of " + std::to_string(rows) + "x" + std::to_string(cols) + " elements is larger than the limit of " +
                           std::to_string(static_cast<long>(options_.max_matrix_elements)));
    Matrix m = f == "eye" ? Matrix(Matrix::Identity(rows, cols)) : f == "zeros" ? Matrix(Matrix::Zero(rows, cols)) : Matrix(Matrix::Ones(rows, cols));
    return constant_block(s, m, hint, e);
  }
  if (f == operators::norm.type && positional.size() == 2) {
    // norm(x, 2), norm(x, inf) and norm(x, "fro") as in MATLAB
    no_named();
    ParamValue kind = positional[1]->kind == Expr::Kind::name && positional[1]->text == "inf"
                          ? ParamValue(std::string(operators::norm.infinity))
                          : constant_value(*positional[1], s);
    std::string type;
    if (auto* text = std::get_if<std::string>(&kind)) type = *text;
    else if (std::get<Matrix>(kind).size() == 1 && std::get<Matrix>(kind)(0, 0) == 2) type = operators::norm.two;
    else fail(positional[1]->location, "norm type must be 2, inf or \"fro\"");
    return operation(s, operators::norm.type, hint, Params{{operators::norm.kind, type}}, e, {positional[0]});
  }
  if (auto it = subsystems_.find(f); it != subsystems_.end()) return instantiate(*it->second.subsystem, e, s, hint, positional, named, named_at);
  if (BlockRegistry::instance().has(f)) {
    Params params;
    for (size_t i = 0; i < named.size(); ++i) params.set(named[i].first, constant_value(*named[i].second, s));
    // Positional arguments past the block's inputs are its parameters in documented
    // order, so terminal(E, 0.5) reads as terminal(E, delta = 0.5).
    const BlockDoc& doc = BlockRegistry::instance().doc(f);
    size_t input_count = doc.inputs.size();
    try {
      input_count = static_cast<size_t>(BlockRegistry::instance().create(f, params)->input_count());
    } catch (const std::exception&) {
    }
    if (positional.size() > input_count && doc.params.empty())
      fail(callee.location, "'" + f + "' takes " + std::to_string(input_count) + " input" + (input_count == 1 ? "" : "s") + ", " +
                                std::to_string(positional.size()) + " given");
    if (positional.size() > input_count) {
      size_t next = 0;
      for (size_t i = input_count; i < positional.size(); ++i) {
        while (next < doc.params.size() && params.has(doc.params[next].name)) ++next;
        if (next == doc.params.size())
          fail(positional[i]->location, "'" + f + "' takes " + std::to_string(input_count) + " input" + (input_count == 1 ? "" : "s") +
                                            " and " + std::to_string(doc.params.size()) + " parameter" + (doc.params.size() == 1 ? "" : "s") +
                                            "; this argument is one too many");
        params.set(doc.params[next].name, constant_value(*positional[i], s));
      }
      positional.resize(input_count);
    }
    for (const auto& pd : doc.params)
      if (pd.is_path && params.has(pd.name) && std::holds_alternative<std::string>(params.values().at(pd.name))) {
        std::filesystem::path file = std::get<std::string>(params.values().at(pd.name));
        if (file.is_relative() && e.location.file)
          params.set(pd.name, (std::filesystem::path(e.location.file->name).parent_path() / file).lexically_normal().string());
      }
    std::vector<Value> inputs;
    std::vector<SourceLocation> where;
    lower_operands(s, positional, inputs, where);
    return operation_on(s, f, hint, params, e, inputs, where);
  }
  std::vector<std::string> candidates = BlockRegistry::instance().names();
  for (const auto& [n, sub] : subsystems_) candidates.push_back(n);
  for (const auto& builtin : builtins) candidates.emplace_back(builtin.name);
  std::string suggestion = closest_match(f, candidates);
  misspelt(callee.location, "unknown block or function '" + f + "'", suggestion);
}

// X(i), X(i, j), X(:, j), X(2:3, :): constant 1-based indices.
Value Lowerer::index(const Expr& e, Scope& s, const std::string& hint, const std::vector<const Expr*>& subscripts) {
  if (subscripts.empty() || subscripts.size() > 2) fail(e.location, "an index takes one or two subscripts");
  Params params;
  auto indices = [&](const Expr* x, const char* what) -> std::optional<Matrix> {
    if (x->kind == Expr::Kind::colon) return std::nullopt;
    Matrix m = constant_matrix(*x, s, what);
    if (m.rows() != 1 && m.cols() != 1) fail(x->location, std::string(what) + " must be a number or a vector");
    return m.reshaped(1, m.size());
  };
  if (subscripts.size() == 1) {
    if (auto m = indices(subscripts[0], "an index")) params.set(operators::index.elements, *m);
    else params.set(operators::index.elements, std::string(":"));
  } else {
    if (auto m = indices(subscripts[0], "a row index")) params.set(operators::index.rows, *m);
    if (auto m = indices(subscripts[1], "a column index")) params.set(operators::index.cols, *m);
  }
  Value base = resolve_name(s, *e.args[0]);
  int id = add_block(s, operators::index.type, hint, params, e);
  connect(base, {id, 0}, e.args[0]->location);
  return block_value(id);
}

Value Lowerer::instantiate(const Subsystem& sub, const Expr& e, Scope& caller, const std::string& hint,
                  const std::vector<const Expr*>& positional, const std::vector<std::pair<std::string, const Expr*>>& named,
                  const std::vector<SourceLocation>& named_at) {
  if (target_->constant_only) fail(e.location, "a subsystem is not a constant");
  if (positional.size() != sub.inputs.size())
    fail(e.location, "subsystem '" + sub.name + "' takes " + std::to_string(sub.inputs.size()) + " input" +
                         (sub.inputs.size() == 1 ? "" : "s") + ", " + std::to_string(positional.size()) + " given",
         {"defined at " + sub.location.str()});
  if (static_cast<int>(instantiating_.size()) >= options_.max_subsystem_depth)
    fail(e.location, "subsystems nested more than " + std::to_string(options_.max_subsystem_depth) + " deep");
  for (const std::string& active : instantiating_)
    if (active == sub.name) fail(e.location, "subsystem '" + sub.name + "' instantiates itself");
  Scope& inner = new_scope();
  const std::string instance = hint.empty() ? target_->diagram->fresh_name(sub.name) : hint;
  inner.prefix = caller.prefix + instance + "/";
  inner.path = caller.path;
  inner.path.push_back(instance);
  auto call_sites = caller.call_sites ? std::make_shared<std::vector<SourceLocation>>(*caller.call_sites)
                                      : std::make_shared<std::vector<SourceLocation>>();
  call_sites->push_back(e.location);
  inner.call_sites = std::move(call_sites);
  inner.caller = &caller;
  for (size_t i = 0; i < sub.inputs.size(); ++i) inner.inputs[sub.inputs[i]] = lower(*positional[i], caller);
  std::vector<std::string> param_names;
  for (const auto& p : sub.params) {
    param_names.push_back(p.name);
    inner.param_decls[p.name] = &p;
  }
  for (size_t i = 0; i < named.size(); ++i) {
    if (!inner.param_decls.count(named[i].first)) {
      std::string h = closest_match(named[i].first, param_names);
      misspelt(named_at[i], "subsystem '" + sub.name + "' has no parameter '" + named[i].first + "'", h);
    }
    inner.params[named[i].first] = constant_value(*named[i].second, caller);
  }
  for (const auto& p : sub.params)
    if (!p.value && !inner.params.count(p.name))
      fail(e.location, "subsystem '" + sub.name + "' needs parameter '" + p.name + "'", {"defined at " + p.location.str()});
  define_all(inner, sub.body);
  instantiating_.push_back(sub.name);
  lower_definitions(inner, sub.body);
  instantiating_.pop_back();
  Value out;
  out.kind = Value::Kind::multi;
  for (size_t i = 0; i < sub.outputs.size(); ++i) {
    const std::string& o = sub.outputs[i];
    if (inner.inputs.count(o)) out.outputs.push_back({o, inner.inputs[o]});
    else if (inner.definitions.count(o)) out.outputs.push_back({o, lower_name(inner, o)});
    else fail(sub.output_locations[i], "output '" + o + "' of subsystem '" + sub.name + "' is never defined");
    if (out.outputs.back().second.kind == Value::Kind::poisoned) throw Abort{};
  }
  if (out.outputs.size() == 1) return out.outputs[0].second;
  return out;
}

}  // namespace terminus::language::detail
