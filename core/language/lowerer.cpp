// Errors and labels shared by every part of the lowering.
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

std::string Lowerer::text_of(const Expr& e) {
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

}  // namespace terminus::language::detail
