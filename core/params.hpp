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

// One parameter in a block's documentation (`terminus blocks NAME`).
struct ParamDoc {
  std::string name;
  std::string default_value;  // "" when the parameter is required
  std::string description;
  bool is_path = false;       // a file name: the language resolves it relative to the diagram
};

// The parameters given to one block. Every read marks the name as used, so the
// compiler can report names the block does not know.
class Params {
 public:
  Params() = default;
  Params(std::initializer_list<std::pair<const std::string, ParamValue>> init) : values_(init) {}

  void set(const std::string& name, ParamValue v) { values_[name] = std::move(v); }
  bool has(const std::string& name) const { return values_.count(name) > 0; }

  Matrix matrix(const std::string& name) const;  // finite
  // A matrix that may hold +-inf (never NaN): the constant block, which carries the language's
  // `inf` into parameters such as limits.
  Matrix matrix_with_infinities(const std::string& name) const;
  // A bound: a number, +inf or -inf (never NaN); the fallback when not given.
  double limit(const std::string& name, double fallback) const;
  Matrix matrix(const std::string& name, const Matrix& fallback) const;
  double scalar(const std::string& name) const;
  double scalar(const std::string& name, double fallback) const;
  double scalar(const std::string& name, double fallback, const Range& allowed) const;
  long integer(const std::string& name, long fallback, long low, long high) const;
  std::string text(const std::string& name) const;
  std::string text(const std::string& name, const std::string& fallback) const;
  std::string choice(const std::string& name, const std::string& fallback,
                     const std::vector<std::string>& allowed) const;

  // Declaring reads: as above, and each also records the parameter's name, default, range and
  // help into the list given to document(), so that a block's documentation is read off the
  // constructor that uses it and cannot drift from it.
  double scalar(const std::string& name, double fallback, const Range& allowed, const std::string& help) const;
  long integer(const std::string& name, long fallback, long low, long high, const std::string& help) const;
  // Params with no values, whose declaring reads append to `into` (each returns its default).
  static Params document(std::vector<ParamDoc>& into);

  const std::map<std::string, ParamValue>& values() const { return values_; }
  // Names given but never read by the block.
  std::vector<std::string> unused() const;

 private:
  const ParamValue* find(const std::string& name) const;
  void declare(const std::string& name, std::string fallback, std::string description) const;
  std::map<std::string, ParamValue> values_;
  std::vector<ParamDoc>* declarations_ = nullptr;
  mutable std::set<std::string> used_;
};

std::string describe(const ParamValue& v);  // "2x2 matrix", "3.5", "\"klu\""

}  // namespace terminus
