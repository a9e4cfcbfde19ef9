#include "core/codegen/emitter.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>

namespace terminus {

std::string literal(double v) {
  if (std::isnan(v)) return "std::numeric_limits<double>::quiet_NaN()";
  if (std::isinf(v)) return v > 0 ? "std::numeric_limits<double>::infinity()" : "-std::numeric_limits<double>::infinity()";
  char buf[40];
  auto r = std::to_chars(buf, buf + sizeof buf, v);  // the shortest text that reads back as v
  std::string text(buf, r.ptr);
  if (text.find_first_of(".e") == std::string::npos) text += ".0";
  return text;
}

std::string literal_list(ConstView m) {
  std::string text = "{";
  for (Index k = 0; k < m.size(); ++k) text += (k ? ", " : "") + literal(m.data()[k]);
  return text + "}";
}

// A short copy as a loop the compiler unrolls (std::copy of a few elements is a call to memmove).
constexpr Index unrolled_up_to = 64;

std::string matrix_view(const std::string& data, Index rows, Index cols) {
  return "Eigen::Map<const Eigen::MatrixXd>(" + data + ", " + std::to_string(rows) + ", " + std::to_string(cols) + ")";
}

std::string writable_matrix_view(const std::string& data, Index rows, Index cols) {
  return "Eigen::Map<Eigen::MatrixXd>(" + data + ", " + std::to_string(rows) + ", " + std::to_string(cols) + ")";
}

std::string copy_code(const std::string& y, const std::string& u, Index n) {
  if (n == 1) return y + "[0] = " + u + "[0];";
  if (n <= unrolled_up_to) return "for (int k = 0; k < " + std::to_string(n) + "; ++k) " + y + "[k] = " + u + "[k];";
  return "std::copy(" + u + ", " + u + " + " + std::to_string(n) + ", " + y + ");";
}

std::string zero_code(const std::string& y, Index n) {
  if (n == 1) return y + "[0] = 0.0;";
  if (n <= unrolled_up_to) return "for (int k = 0; k < " + std::to_string(n) + "; ++k) " + y + "[k] = 0.0;";
  return "std::fill(" + y + ", " + y + " + " + std::to_string(n) + ", 0.0);";
}

namespace {

// Runs of k where both k and map[k] step by one: [start, end) in k.
std::vector<std::pair<size_t, size_t>> runs_of(const std::vector<Index>& map) {
  std::vector<std::pair<size_t, size_t>> runs;
  for (size_t k = 0; k < map.size(); ++k)
    if (!runs.empty() && runs.back().second == k && map[k] == map[k - 1] + 1) ++runs.back().second;
    else runs.push_back({k, k + 1});
  return runs;
}

std::string table(const std::vector<Index>& map) {
  std::string text = "static constexpr long map[] = {";
  for (size_t k = 0; k < map.size(); ++k) text += (k ? ", " : "") + std::to_string(map[k]);
  return text + "};";
}

std::string plus(const std::string& p, Index offset) { return offset == 0 ? p : "(" + p + " + " + std::to_string(offset) + ")"; }

}  // namespace

std::string gather_code(const std::string& y, const std::string& u, const std::vector<Index>& from) {
  const auto runs = runs_of(from);
  if (runs.size() > 8) {
    return "{\n  " + table(from) + "\n  for (long k = 0; k < " + std::to_string(from.size()) + "; ++k) " + y + "[k] = " + u + "[map[k]];\n}";
  }
  std::string code;
  for (const auto& [start, end] : runs)
    code += (code.empty() ? "" : "\n") + copy_code(plus(y, static_cast<Index>(start)), plus(u, from[start]), static_cast<Index>(end - start));
  return code;
}

std::string scatter_code(const std::string& y, const std::string& u, const std::vector<Index>& to) {
  const auto runs = runs_of(to);
  if (runs.size() > 8) {
    return "{\n  " + table(to) + "\n  for (long k = 0; k < " + std::to_string(to.size()) + "; ++k) " + y + "[map[k]] = " + u + "[k];\n}";
  }
  std::string code;
  for (const auto& [start, end] : runs)
    code += (code.empty() ? "" : "\n") + copy_code(plus(y, to[start]), plus(u, static_cast<Index>(start)), static_cast<Index>(end - start));
  return code;
}

}  // namespace terminus
