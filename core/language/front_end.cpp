// Lowering: every expression becomes blocks and connections of a Diagram. Names are
// resolved lazily, so definitions may come in any order; a name used before its
// definition is finished (feedback) is connected once everything is lowered.
#include "core/language/front_end.hpp"

#include "core/evaluate_constant.hpp"
#include "core/language/operators.hpp"
#include "core/registry.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace terminus::language {

namespace {

struct Scope;
struct NamedOutput;

// What an expression lowers to.
struct Value {
  enum class Kind { signal, forward, multi, text, poisoned };
  Kind kind = Kind::poisoned;
  SignalRef signal;
  // forward: a name whose definition is still being lowered, with what was applied to it
  Scope* scope = nullptr;
  std::string name;
  std::vector<std::string> fields;
  int order = 0;
  // multi: the named outputs of a block or subsystem instance
  std::vector<NamedOutput> outputs;
  std::string text;
  SourceLocation location;

  static Value of(SignalRef s);
  static Value poison();
};

struct NamedOutput {
  std::string first;  // the output's name
  Value second;
};

Value Value::of(SignalRef s) {
  Value v;
  v.kind = Kind::signal;
  v.signal = s;
  return v;
}
Value Value::poison() { return {}; }

struct Scope {
  std::string prefix;              // block-name prefix: "", "znn#1/"
  std::vector<std::string> path;   // subsystem instances, outermost first
  std::map<std::string, const Definition*> definitions;
  std::map<std::string, Value> values;
  std::set<std::string> in_progress;
  std::map<std::string, Value> inputs;
  std::map<std::string, const ParamDecl*> param_decls;
  std::map<std::string, ParamValue> params;
  std::map<std::string, std::shared_ptr<const SourceFile>> override_files;  // --set texts
  std::map<std::string, ExprPtr> override_exprs;
  std::set<std::string> params_in_progress;
  std::map<std::string, SourceLocation> param_locations;
  Scope* caller = nullptr;  // where a subsystem's parameter values are evaluated
};

struct SubsystemEntry {
  const Subsystem* subsystem;
};

// Blocks go into a target diagram: the real one, or a scratch one for a constant.
struct Target {
  Diagram* diagram = nullptr;
  int clock = -1;
  std::map<std::pair<const Scope*, std::string>, int> param_blocks;
  struct Pending {
    Value forward;
    InputRef to;
    SourceLocation where;
  };
  std::vector<Pending> pending;
  bool constant_only = false;
  // Anonymous stateless blocks by (type, parameters, inputs): `sin(3*t)` written twice is
  // one block, so it is computed (and differentiated) once.
  std::map<std::string, int> shared;
  // The 1x1 constant blocks (numbers, scalar params) and their values.
  std::map<int, double> scalar_constants;
};

class Lowerer {
 public:
  Lowerer(const LoadOptions& options, std::vector<Diagnostic>& errors) : options_(options), errors_(errors) {}

  void add_subsystems(const Program& program) {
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

  LoadedDiagram lower(const Program& program) {
    LoadedDiagram out;
    Target target;
    target.diagram = &out.diagram;
    target_ = &target;
    Scope& global = new_scope();
    for (const auto& p : program.params) {
      if (global.param_decls.count(p.name)) {
        error(p.location, "parameter '" + p.name + "' is declared twice");
        continue;
      }
      global.param_decls[p.name] = &p;
      global.param_locations[p.name] = p.location;
    }
    apply_overrides(global);
    define_all(global, program.definitions);
    for (const auto& [name, decl] : global.param_decls) {
      (void)decl;
      if (auto v = param_value(global, name, decl->location)) out.params[name] = *v;
    }
    lower_definitions(global, program.definitions);
    for (const auto& item : program.logs) log(global, item);
    resolve_pending(target);
    settings(global, program, out);
    return out;
  }

 private:
  // ---- errors ---------------------------------------------------------------
  struct Abort {};  // the current definition cannot be lowered; its errors are recorded

  [[noreturn]] void fail(const SourceLocation& where, std::string message, std::vector<std::string> notes = {}) {
    error(where, std::move(message), std::move(notes));
    throw Abort{};
  }
  void error(const SourceLocation& where, std::string message, std::vector<std::string> notes = {}) {
    errors_.push_back({where, std::move(message), std::move(notes)});
  }

  Scope& new_scope() { return scopes_.emplace_back(); }

  static std::string text_of(const Expr& e) {
    if (!e.location.file) return e.text;
    const std::string& t = e.location.file->text;
    if (e.begin >= e.end || e.end > t.size()) return e.text;
    std::string s = t.substr(e.begin, e.end - e.begin);
    std::string out;
    bool space = false;
    for (char c : s) {  // one line, single spaces: labels for messages and graphs
      if (c == '\n' || c == '\r' || c == '\t' || c == ' ') {
        space = true;
        continue;
      }
      if (space && !out.empty()) out += ' ';
      space = false;
      out += c;
    }
    return out.size() > 80 ? out.substr(0, 77) + "..." : out;
  }

  // ---- blocks ---------------------------------------------------------------
  int add_block(Scope& s, const std::string& type, const std::string& hint, const Params& params, const Expr& e) {
    if (target_->diagram->size() >= static_cast<int>(options_.max_blocks))
      fail(e.location, "the diagram has more than " + std::to_string(options_.max_blocks) + " blocks");
    BlockInfo info;
    info.location = e.location;
    info.label = hint.empty() ? text_of(e) : hint;
    info.scope = s.path;
    std::string name = hint.empty() ? "" : s.prefix + hint;
    if (hint.empty() || target_->diagram->find(name) >= 0) name = target_->diagram->fresh_name(s.prefix + type);
    try {
      return target_->diagram->add(type, name, params, info);
    } catch (const DiagramError& err) {
      for (const auto& d : err.diagnostics()) errors_.push_back(d);
      throw Abort{};
    }
  }

  void connect(const Value& v, InputRef to, const SourceLocation& where) {
    switch (v.kind) {
      case Value::Kind::signal: target_->diagram->connect(v.signal, to, where); return;
      case Value::Kind::forward: target_->pending.push_back({v, to, where}); return;
      case Value::Kind::multi: fail(where, "this has several outputs (" + output_list(v) + "); pick one, as in name." + v.outputs[0].first);
      case Value::Kind::text: fail(where, "a string cannot be a signal");
      case Value::Kind::poisoned: throw Abort{};
    }
  }

  static std::string output_list(const Value& v) {
    std::string s;
    for (const auto& o : v.outputs) s += (s.empty() ? "" : ", ") + o.first;
    return s;
  }

  Value block_value(int id) {
    const Block& b = *target_->diagram->block(id).block;
    if (b.output_count() == 1) return Value::of({id, 0, 0});
    Value v;
    v.kind = Value::Kind::multi;
    for (int p = 0; p < b.output_count(); ++p) v.outputs.push_back({b.output_name(p), Value::of({id, p, 0})});
    return v;
  }

  Value constant_block(Scope& s, const Matrix& m, const std::string& hint, const Expr& e) {
    Value v = operation_on(s, operators::constant.type, hint, Params{{operators::constant.value, m}}, e, {}, {});
    if (m.size() == 1 && v.kind == Value::Kind::signal) target_->scalar_constants[v.signal.block] = m(0, 0);
    return v;
  }

  // A term of a sum: k*u or u*k with k a constant scalar is u, with k returned in `weight`
  // (the sum takes it as the term's weight, so `a - gain*S(E)` is one block, not two).
  Value sum_term(const Expr& e, Scope& s, double& weight) {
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
  Value operation(Scope& s, const std::string& type, const std::string& hint, const Params& params, const Expr& e,
                  const std::vector<const Expr*>& operands) {
    std::vector<Value> values;
    std::vector<SourceLocation> where;
    lower_operands(s, operands, values, where);
    return operation_on(s, type, hint, params, e, values, where);
  }

  void lower_operands(Scope& s, const std::vector<const Expr*>& operands, std::vector<Value>& values, std::vector<SourceLocation>& where) {
    for (const Expr* o : operands) {
      values.push_back(lower(*o, s));
      where.push_back(o->location);
    }
  }

  // The block for already lowered inputs: an existing identical one if there is one.
  Value operation_on(Scope& s, const std::string& type, const std::string& hint, const Params& params, const Expr& e,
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

  // ---- names ----------------------------------------------------------------
  void define_all(Scope& s, const std::vector<Definition>& defs) {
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
  void lower_definitions(Scope& s, const std::vector<Definition>& defs) {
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
  }

  Value lower_name(Scope& s, const std::string& name) {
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
      v = lower(*d->value, s, d->names.size() == 1 ? name : "");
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

  std::vector<std::string> known_names(const Scope& s) {
    std::vector<std::string> names{"t", "pi", "inf"};
    for (const auto& [n, d] : s.definitions) names.push_back(n);
    for (const auto& [n, v] : s.inputs) names.push_back(n);
    for (const auto& [n, d] : s.param_decls) names.push_back(n);
    for (const auto& [n, v] : s.params) names.push_back(n);
    return names;
  }

  Value resolve_name(Scope& s, const Expr& e) {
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
    fail(e.location, "unknown name '" + n + "'" + (hint.empty() ? "" : "; did you mean '" + hint + "'?"));
  }

  // ---- parameters -----------------------------------------------------------
  void apply_overrides(Scope& global) {
    for (const auto& [name, text] : options_.overrides) {
      SourceLocation where;
      if (!global.param_decls.count(name)) {
        std::vector<std::string> names;
        for (const auto& [n, d] : global.param_decls) names.push_back(n);
        std::string hint = closest_match(name, names);
        error(where, "--set " + name + ": the diagram has no parameter '" + name + "'" +
                         (hint.empty() ? "" : "; did you mean '" + hint + "'?"));
        continue;
      }
      auto file = std::make_shared<SourceFile>(SourceFile{"--set " + name, text});
      std::vector<Diagnostic> parse_errors;
      ExprPtr value = parse_expression(file, parse_errors);
      if (!value) {
        for (auto& d : parse_errors) errors_.push_back(std::move(d));
        continue;
      }
      global.override_files[name] = file;
      global.override_exprs[name] = std::move(value);
    }
  }

  std::optional<ParamValue> param_value(Scope& s, const std::string& name, const SourceLocation& used_at) {
    if (auto it = s.params.find(name); it != s.params.end()) return it->second;
    if (s.params_in_progress.count(name)) {
      error(used_at, "parameter '" + name + "' is defined in terms of itself");
      return std::nullopt;
    }
    const Expr* expr = nullptr;
    if (auto it = s.override_exprs.find(name); it != s.override_exprs.end()) expr = it->second.get();
    else if (auto d = s.param_decls.find(name); d != s.param_decls.end() && d->second->value) expr = d->second->value.get();
    if (!expr) {
      error(used_at, "parameter '" + name + "' has no value");
      return std::nullopt;
    }
    s.params_in_progress.insert(name);
    std::optional<ParamValue> v;
    try {
      v = constant_value(*expr, s);
      s.params[name] = *v;
    } catch (const Abort&) {
    }
    s.params_in_progress.erase(name);
    return v;
  }

  // The value of a constant expression: lowered into a scratch diagram and evaluated by its blocks.
  ParamValue constant_value(const Expr& e, Scope& s) {
    if (e.kind == Expr::Kind::number) return Matrix::Constant(1, 1, e.number);
    if (e.kind == Expr::Kind::string) return e.text;
    Diagram scratch;
    Target t;
    t.diagram = &scratch;
    t.constant_only = true;
    Target* saved = target_;
    target_ = &t;
    Value v;
    try {
      v = lower(e, s);
    } catch (...) {
      target_ = saved;
      throw;
    }
    target_ = saved;
    if (v.kind == Value::Kind::text) return v.text;
    if (v.kind != Value::Kind::signal) fail(e.location, "expected a constant value");
    try {
      return evaluate_constant(std::move(scratch), v.signal);
    } catch (const DiagramError& err) {
      for (const auto& d : err.diagnostics()) errors_.push_back(d);
      throw Abort{};
    }
  }

  Matrix constant_matrix(const Expr& e, Scope& s, const char* what) {
    ParamValue v = constant_value(e, s);
    if (!std::holds_alternative<Matrix>(v)) fail(e.location, std::string(what) + " must be a number or a matrix");
    return std::get<Matrix>(v);
  }

  double constant_scalar(const Expr& e, Scope& s, const char* what) {
    Matrix m = constant_matrix(e, s, what);
    if (m.size() != 1) fail(e.location, std::string(what) + " must be a scalar, not " + std::to_string(m.rows()) + "x" + std::to_string(m.cols()));
    return m(0, 0);
  }

  long constant_integer(const Expr& e, Scope& s, const char* what, long low, long high) {
    Matrix m = constant_matrix(e, s, what);
    if (m.size() != 1 || m(0, 0) != std::floor(m(0, 0)) || m(0, 0) < low || m(0, 0) > high)
      fail(e.location, std::string(what) + " must be a whole number from " + std::to_string(low) + " to " + std::to_string(high));
    return static_cast<long>(m(0, 0));
  }

  // ---- expressions ----------------------------------------------------------
  Value lower(const Expr& e, Scope& s, const std::string& hint = "") {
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

  Value binary(const Expr& e, Scope& s, const std::string& hint) {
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

  Matrix range(const Expr& e, Scope& s) {
    double first = constant_scalar(*e.args[0], s, "a range's start");
    double step = e.args.size() == 3 ? constant_scalar(*e.args[1], s, "a range's step") : 1.0;
    double last = constant_scalar(*e.args.back(), s, "a range's end");
    if (step == 0 || !std::isfinite(first) || !std::isfinite(step) || !std::isfinite(last))
      fail(e.location, "a range needs finite bounds and a non-zero step");
    double count = std::floor((last - first) / step + 1e-10) + 1;
    if (count > options_.max_matrix_elements)
      fail(e.location, "range has more than " + std::to_string(static_cast<long>(options_.max_matrix_elements)) + " elements");
    if (count < 0) count = 0;
    Matrix m(1, static_cast<Index>(count));
    for (Index i = 0; i < m.cols(); ++i) m(0, i) = first + static_cast<double>(i) * step;
    return m;
  }

  Value matrix(const Expr& e, Scope& s, const std::string& hint) {
    if (e.args.empty()) return constant_block(s, Matrix(0, 0), hint, e);
    if (e.args.size() == 1) return lower(*e.args[0], s, hint);
    Matrix layout(1, static_cast<Index>(e.row_sizes.size()));
    for (size_t i = 0; i < e.row_sizes.size(); ++i) layout(0, static_cast<Index>(i)) = e.row_sizes[i];
    std::vector<const Expr*> elements;
    for (const auto& a : e.args) elements.push_back(a.get());
    return operation(s, operators::concat.type, hint, Params{{operators::concat.layout, layout}}, e, elements);
  }

  Value field(const Expr& e, Scope& s) {
    Value base = lower(*e.args[0], s);
    return pick(base, e.text, e.location);
  }

  Value pick(const Value& base, const std::string& field, const SourceLocation& where) {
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
    fail(where, "no output '" + field + "'; the outputs are " + output_list(base) + (hint.empty() ? "" : "; did you mean '" + hint + "'?"));
  }

  static Value derivative(Value v, int n, const SourceLocation& where, Lowerer& self) {
    switch (v.kind) {
      case Value::Kind::signal: v.signal.order += n; return v;
      case Value::Kind::forward: v.order += n; return v;
      case Value::Kind::multi: self.fail(where, "der() of something with several outputs (" + output_list(v) + "); pick one first");
      case Value::Kind::text: self.fail(where, "der() of a string");
      case Value::Kind::poisoned: throw Abort{};
    }
    throw Abort{};
  }

  Value call(const Expr& e, Scope& s, const std::string& hint) {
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
    // A signal (or input) followed by parentheses is indexing.
    if (s.inputs.count(f) || s.definitions.count(f)) {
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
      no_named();
      arity(1, 2);
      int n = positional.size() == 2 ? static_cast<int>(constant_integer(*positional[1], s, "the order of der", 1, 16)) : 1;
      return derivative(lower(*positional[0], s), n, e.location, *this);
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
    for (const char* builtin : {"der", "eye", "zeros", "ones"}) candidates.push_back(builtin);
    std::string suggestion = closest_match(f, candidates);
    fail(callee.location, "unknown block or function '" + f + "'" + (suggestion.empty() ? "" : "; did you mean '" + suggestion + "'?"));
  }

  // X(i), X(i, j), X(:, j), X(2:3, :): constant 1-based indices.
  Value index(const Expr& e, Scope& s, const std::string& hint, const std::vector<const Expr*>& subscripts) {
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

  Value instantiate(const Subsystem& sub, const Expr& e, Scope& caller, const std::string& hint,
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
        fail(named_at[i], "subsystem '" + sub.name + "' has no parameter '" + named[i].first + "'" + (h.empty() ? "" : "; did you mean '" + h + "'?"));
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

  // ---- after lowering -------------------------------------------------------
  // Follows forward references to what they name; meeting a name twice is a cycle of
  // definitions with no block in between (x = x, a = b with b = a, y = y.out).
  Value resolve(Value v) {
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

  void resolve_pending(Target& t) {
    for (const auto& p : t.pending) {
      try {
        connect(resolve(p.forward), p.to, p.where);
      } catch (const Abort&) {
      }
    }
    t.pending.clear();
  }

  void log(Scope& global, const LogItem& item) {
    try {
      Value v = resolve(lower(*item.value, global, item.alias));
      if (v.kind == Value::Kind::poisoned) return;
      if (v.kind == Value::Kind::multi) fail(item.value->location, "cannot log something with several outputs (" + output_list(v) + "); log each");
      if (v.kind != Value::Kind::signal) fail(item.value->location, "only signals can be logged");
      std::string name = item.alias.empty() ? text_of(*item.value) : item.alias;
      try {
        target_->diagram->log(name, v.signal, item.value->location);
      } catch (const DiagramError& err) {
        for (const auto& d : err.diagnostics()) errors_.push_back(d);
      }
    } catch (const Abort&) {
    }
  }

  void settings(Scope& global, const Program& program, LoadedDiagram& out) {
    SimulationSettings& s = out.settings;
    for (const auto& setting : program.settings) {
      try {
        const std::string& n = setting.name;
        if (out.settings_given.count(n)) fail(setting.location, "setting '" + n + "' is given twice");
        out.settings_given.insert(n);
        const terminus::Setting* known = find_setting(n);
        if (!known) {
          std::string hint = closest_match(n, setting_names());
          fail(setting.location, "unknown setting '" + n + "'" + (hint.empty() ? "" : "; did you mean '" + hint + "'?"));
        }
        if (known->kind == SettingKind::solver) {
          const Expr& v = *setting.value;
          if (v.kind == Expr::Kind::name && !global.param_decls.count(v.text)) s.solver = v.text;  // solver = ode4
          else if (auto p = constant_value(v, global); std::holds_alternative<std::string>(p)) s.solver = std::get<std::string>(p);
          else fail(v.location, "solver must be a name such as ode4 or ode45");
          if (!SolverRegistry::instance().find(s.solver)) {
            std::string hint = closest_match(s.solver, solver_names());
            fail(v.location, "unknown solver '" + s.solver + "'" + (hint.empty() ? "" : "; did you mean '" + hint + "'?"));
          }
          continue;
        }
        Matrix m = constant_matrix(*setting.value, global, ("setting '" + n + "'").c_str());
        if (m.size() != 1) fail(setting.value->location, "setting '" + n + "' must be a number");
        const std::string why = setting_violation(*known, m(0, 0));
        if (!why.empty()) fail(setting.value->location, "setting '" + n + "' " + why);
        known->set(s, m(0, 0));
      } catch (const Abort&) {
      }
    }
  }

  const LoadOptions& options_;
  std::vector<Diagnostic>& errors_;
  std::deque<Scope> scopes_;
  std::map<std::string, SubsystemEntry> subsystems_;
  std::vector<std::string> instantiating_;
  Target* target_ = nullptr;
  int depth_ = 0;
};

std::string read_file(const std::string& path, size_t limit, bool& ok, std::string& why) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    ok = false;
    why = "is a directory";
    return {};
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    ok = false;
    why = "cannot be opened";
    return {};
  }
  std::string text;
  char buf[65536];
  while (in.read(buf, sizeof buf) || in.gcount() > 0) {
    text.append(buf, static_cast<size_t>(in.gcount()));
    if (text.size() > limit) break;  // the parser reports the size
  }
  ok = true;
  return text;
}

// Parses a file and, recursively, the files it uses; programs are kept alive in `programs`.
void load_program(const std::shared_ptr<const SourceFile>& file, const LoadOptions& options,
                  std::vector<Diagnostic>& errors, std::deque<Program>& programs,
                  std::vector<std::string>& use_stack, std::set<std::string>& loaded) {
  programs.push_back(parse(file, errors, options.limits));
  const Program& p = programs.back();
  std::filesystem::path dir = std::filesystem::path(file->name).parent_path();
  for (const auto& u : p.uses) {
    std::filesystem::path target = dir / u.path;
    std::error_code ec;
    std::string canonical = std::filesystem::weakly_canonical(target, ec).string();
    if (ec) canonical = target.lexically_normal().string();
    if (std::find(use_stack.begin(), use_stack.end(), canonical) != use_stack.end()) {
      std::vector<std::string> chain;
      for (const auto& f : use_stack) chain.push_back("uses " + f);
      errors.push_back({u.location, "use \"" + u.path + "\" makes a cycle of files", chain});
      continue;
    }
    if (loaded.count(canonical)) continue;
    if (static_cast<int>(use_stack.size()) >= options.max_use_depth) {
      errors.push_back({u.location, "files nested by 'use' more than " + std::to_string(options.max_use_depth) + " deep", {}});
      continue;
    }
    bool ok = false;
    std::string why;
    std::string text = read_file(target.string(), options.limits.max_file_bytes + 1, ok, why);
    if (!ok) {
      errors.push_back({u.location, "use \"" + u.path + "\": " + target.string() + " " + why, {}});
      continue;
    }
    loaded.insert(canonical);
    use_stack.push_back(canonical);
    load_program(std::make_shared<SourceFile>(SourceFile{target.lexically_normal().string(), std::move(text)}), options,
                 errors, programs, use_stack, loaded);
    use_stack.pop_back();
  }
}

LoadedDiagram load(const std::shared_ptr<const SourceFile>& file, const LoadOptions& options) {
  std::vector<Diagnostic> errors;
  std::deque<Program> programs;
  std::error_code ec;
  std::string canonical = std::filesystem::weakly_canonical(file->name, ec).string();
  std::vector<std::string> use_stack{ec ? file->name : canonical};
  std::set<std::string> loaded{use_stack[0]};
  load_program(file, options, errors, programs, use_stack, loaded);
  if (!errors.empty()) throw DiagramError(std::move(errors));
  Lowerer lowerer(options, errors);
  for (const auto& p : programs) lowerer.add_subsystems(p);
  LoadedDiagram out = lowerer.lower(programs.front());
  if (!errors.empty()) throw DiagramError(std::move(errors));
  return out;
}

}  // namespace

LoadedDiagram load_diagram_text(const std::string& name, std::string text, const LoadOptions& options) {
  return load(std::make_shared<SourceFile>(SourceFile{name, std::move(text)}), options);
}

LoadedDiagram load_diagram_file(const std::string& path, const LoadOptions& options) {
  bool ok = false;
  std::string why;
  std::string text = read_file(path, options.limits.max_file_bytes + 1, ok, why);
  if (!ok) throw DiagramError(SourceLocation{}, path + " " + why);
  return load_diagram_text(path, std::move(text), options);
}

}  // namespace terminus::language
