#include "core/params.hpp"

#include "core/error.hpp"

#include <cmath>
#include <cstdio>

namespace terminus {

static std::string number(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

bool Range::contains(double v) const {
  if (std::isnan(v)) return false;
  bool above = low_open ? v > low : v >= low;
  bool below = high_open ? v < high : v <= high;
  return above && below;
}

std::string Range::str() const {
  return std::string(low_open ? "(" : "[") + number(low) + ", " + number(high) + (high_open ? ")" : "]");
}

std::string describe(const ParamValue& v) {
  if (auto* s = std::get_if<std::string>(&v)) return "\"" + *s + "\"";
  const Matrix& m = std::get<Matrix>(v);
  if (m.size() == 1) return number(m(0, 0));
  return std::to_string(m.rows()) + "x" + std::to_string(m.cols()) + " matrix";
}

const ParamValue* Params::find(const std::string& name) const {
  auto it = values_.find(name);
  if (it == values_.end()) return nullptr;
  used_.insert(name);
  return &it->second;
}

Matrix Params::matrix_with_infinities(const std::string& name) const {
  const ParamValue* v = find(name);
  if (!v) throw ParameterError(name, "missing parameter '" + name + "'");
  if (!std::holds_alternative<Matrix>(*v))
    throw ParameterError(name, "parameter '" + name + "' must be a number or a matrix, not " + describe(*v));
  const Matrix& m = std::get<Matrix>(*v);
  if (m.array().isNaN().any()) throw ParameterError(name, "parameter '" + name + "' is NaN");
  return m;
}

Matrix Params::matrix(const std::string& name) const {
  Matrix m = matrix_with_infinities(name);
  if (!m.allFinite()) throw ParameterError(name, "parameter '" + name + "' must be finite");
  return m;
}

double Params::limit(const std::string& name, double fallback) const {
  if (!has(name)) return fallback;
  Matrix m = matrix_with_infinities(name);
  if (m.size() != 1) throw ParameterError(name, "parameter '" + name + "' must be a scalar, not " + describe(m));
  return m(0, 0);
}

Matrix Params::matrix(const std::string& name, const Matrix& fallback) const {
  return has(name) ? matrix(name) : fallback;
}

double Params::scalar(const std::string& name) const {
  Matrix m = matrix(name);
  if (m.size() != 1)
    throw ParameterError(name, "parameter '" + name + "' must be a scalar, not " + describe(m));
  return m(0, 0);
}

double Params::scalar(const std::string& name, double fallback) const {
  return has(name) ? scalar(name) : fallback;
}

double Params::scalar(const std::string& name, double fallback, const Range& allowed) const {
  double v = scalar(name, fallback);
  if (!allowed.contains(v))
    throw ParameterError(name, "parameter '" + name + "' = " + number(v) + " is out of range; allowed: " + allowed.str());
  return v;
}

long Params::integer(const std::string& name, long fallback, long low, long high) const {
  double v = scalar(name, static_cast<double>(fallback));
  if (v != std::floor(v) || v < low || v > high)
    throw ParameterError(name, "parameter '" + name + "' = " + number(v) + " must be a whole number in [" +
                                   std::to_string(low) + ", " + std::to_string(high) + "]");
  return static_cast<long>(v);
}

Params Params::document(std::vector<ParamDoc>& into) {
  Params p;
  p.declarations_ = &into;
  return p;
}

void Params::declare(const std::string& name, std::string fallback, std::string description) const {
  if (declarations_) declarations_->push_back({name, std::move(fallback), std::move(description)});
}

double Params::scalar(const std::string& name, double fallback, const Range& allowed, const std::string& help) const {
  const bool bounded = std::isfinite(allowed.low) || std::isfinite(allowed.high);
  declare(name, number(fallback), bounded ? help + ", in " + allowed.str() : help);
  return scalar(name, fallback, allowed);
}

long Params::integer(const std::string& name, long fallback, long low, long high, const std::string& help) const {
  declare(name, std::to_string(fallback), help + ", a whole number in [" + std::to_string(low) + ", " + std::to_string(high) + "]");
  return integer(name, fallback, low, high);
}

std::string Params::text(const std::string& name) const {
  const ParamValue* v = find(name);
  if (!v) throw ParameterError(name, "missing parameter '" + name + "'");
  if (!std::holds_alternative<std::string>(*v))
    throw ParameterError(name, "parameter '" + name + "' must be a string, not " + describe(*v));
  return std::get<std::string>(*v);
}

std::string Params::text(const std::string& name, const std::string& fallback) const {
  return has(name) ? text(name) : fallback;
}

std::string Params::choice(const std::string& name, const std::string& fallback,
                           const std::vector<std::string>& allowed) const {
  std::string v = text(name, fallback);
  for (const auto& a : allowed)
    if (a == v) return v;
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
  throw ParameterError(name, "parameter '" + name + "' = \"" + v + "\" is not one of: " + list);
}

std::vector<std::string> Params::unused() const {
  std::vector<std::string> out;
  for (const auto& [name, value] : values_)
    if (!used_.count(name)) out.push_back(name);
  return out;
}

}  // namespace terminus
