// Errors and labels shared by every part of the lowering.
#include "core/language/format.hpp"
#include "core/language/lowerer.hpp"

namespace terminus::language::detail {

Value Value::of(SignalRef s) {
  Value v;
  v.kind = Kind::signal;
  v.signal = s;
  return v;
}
Value Value::poison() { return {}; }

void Lowerer::fail(const SourceLocation& where, std::string message, std::vector<std::string> notes) {
  error(where, std::move(message), std::move(notes));
  throw Abort{};
}

void Lowerer::error(const SourceLocation& where, std::string message, std::vector<std::string> notes) {
  errors_.push_back({where, std::move(message), std::move(notes)});
}

void Lowerer::misspelt(const SourceLocation& where, const std::string& message, const std::string& hint) {
  error(where, message + did_you_mean(hint));
  errors_.back().replacement = hint;
  throw Abort{};
}

std::string Lowerer::text_of(const Expr& e) {
  if (!e.location.file) return e.text;
  const std::string& t = e.location.file->text;
  if (e.begin >= e.end || e.end > t.size()) return e.text;
  // One line, spaced as `terminus fmt` spaces it, whatever the layout: labels for messages and
  // graphs, and the names of logged expressions.
  const std::string out = canonical_expression(t.substr(e.begin, e.end - e.begin));
  return out.size() > 80 ? out.substr(0, 77) + "..." : out;
}

}  // namespace terminus::language::detail
