// Named block parameters: numbers, matrices and strings, read with defaults and validated.
#pragma once

#include "core/value.hpp"

#include <map>
#include <optional>
#include <set>
#include <string>
#include <variant>
#include <vector>

namespace terminus {

using ParamValue = std::variant<Matrix, std::string>;  // a number is a 1x1 matrix

// An interval for validation; "(0, 1)" open, "[0, inf)" half-open.
struct Range {
  double low = -std::numeric_limits<double>::infinity();
  double high = std::numeric_limits<double>::infinity();
  bool low_open = true;
  bool high_open = true;

  static Range open(double lo, double hi) { return {lo, hi, true, true}; }
  static Range closed(double lo, double hi) { return {lo, hi, false, false}; }
  static Range positive() { return {0.0, std::numeric_limits<double>::infinity(), true, true}; }
  static Range non_negative() { return {0.0, std::numeric_limits<double>::infinity(), false, true}; }

  bool contains(double v) const;
  std::string str() const;
};

// The parameters given to one block. Every read marks the name as used, so the
// compiler can report names the block does not know.
class Params {
 public:
  Params() = default;
  Params(std::initializer_list<std::pair<const std::string, ParamValue>> init) : values_(init) {}

  void set(const std::string& name, ParamValue v) { values_[name] = std::move(v); }
  bool has(const std::string& name) const { return values_.count(name) > 0; }

  Matrix matrix(const std::string& name) const;
  Matrix matrix(const std::string& name, const Matrix& fallback) const;
  double scalar(const std::string& name) const;
  double scalar(const std::string& name, double fallback) const;
  double scalar(const std::string& name, double fallback, const Range& allowed) const;
  long integer(const std::string& name, long fallback, long low, long high) const;
  std::string text(const std::string& name) const;
  std::string text(const std::string& name, const std::string& fallback) const;
  std::string choice(const std::string& name, const std::string& fallback,
                     const std::vector<std::string>& allowed) const;

  const std::map<std::string, ParamValue>& values() const { return values_; }
  // Names given but never read by the block.
  std::vector<std::string> unused() const;

 private:
  const ParamValue* find(const std::string& name) const;
  std::map<std::string, ParamValue> values_;
  mutable std::set<std::string> used_;
};

std::string describe(const ParamValue& v);  // "2x2 matrix", "3.5", "\"klu\""

}  // namespace terminus
