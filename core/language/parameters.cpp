// Parameters, --set overrides and constant values. A constant expression is lowered into a
// scratch diagram and evaluated by its blocks (core/evaluate_constant.hpp), so it means the
// same in a parameter as in the network.
#include "core/language/lowerer.hpp"
#include "core/evaluate_constant.hpp"

#include <cmath>

namespace terminus::language::detail {

void Lowerer::apply_overrides(Scope& global) {
  for (const auto& [name, text] : options_.overrides) {
    SourceLocation where;
    if (!global.param_decls.count(name)) {
      std::vector<std::string> names;
      for (const auto& [n, d] : global.param_decls) names.push_back(n);
      std::string hint = closest_match(name, names);
      error(where, "--set " + name + ": the diagram has no parameter '" + name + "'" + did_you_mean(hint));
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

std::optional<ParamValue> Lowerer::param_value(Scope& s, const std::string& name, const SourceLocation& used_at) {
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
ParamValue Lowerer::constant_value(const Expr& e, Scope& s) {
  if (e.kind == Expr::Kind::number) return Matrix::Constant(1, 1, e.number);
  if (e.kind == Expr::Kind::string) return e.text;
  Diagram scratch;
  Target t;
  t.diagram = &scratch;
  t.constant_only = true;
  Value v;
  {
    Into scratch_target(*this, &t);
    v = lower(e, s);
  }
  if (v.kind == Value::Kind::text) return v.text;
  if (v.kind != Value::Kind::signal) fail(e.location, "expected a constant value");
  try {
    return evaluate_constant(std::move(scratch), v.signal);
  } catch (const DiagramError& err) {
    for (const auto& d : err.diagnostics()) errors_.push_back(d);
    throw Abort{};
  }
}

Matrix Lowerer::constant_matrix(const Expr& e, Scope& s, const char* what) {
  ParamValue v = constant_value(e, s);
  if (!std::holds_alternative<Matrix>(v)) fail(e.location, std::string(what) + " must be a number or a matrix");
  return std::get<Matrix>(v);
}

double Lowerer::constant_scalar(const Expr& e, Scope& s, const char* what) {
  Matrix m = constant_matrix(e, s, what);
  if (m.size() != 1) fail(e.location, std::string(what) + " must be a scalar, not " + std::to_string(m.rows()) + "x" + std::to_string(m.cols()));
  return m(0, 0);
}

long Lowerer::constant_integer(const Expr& e, Scope& s, const char* what, long low, long high) {
  Matrix m = constant_matrix(e, s, what);
  if (m.size() != 1 || m(0, 0) != std::floor(m(0, 0)) || m(0, 0) < low || m(0, 0) > high)
    fail(e.location, std::string(what) + " must be a whole number from " + std::to_string(low) + " to " + std::to_string(high));
  return static_cast<long>(m(0, 0));
}

Matrix Lowerer::range(const Expr& e, Scope& s) {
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

}  // namespace terminus::language::detail
