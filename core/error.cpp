#include "core/error.hpp"

#include <algorithm>
#include <cstdio>

namespace terminus {

std::string_view SourceFile::line(int line_number) const {
  if (line_number < 1) return {};
  std::string_view rest(text);
  for (int i = 1; i < line_number; ++i) {
    auto nl = rest.find('\n');
    if (nl == std::string_view::npos) return {};
    rest.remove_prefix(nl + 1);
  }
  auto nl = rest.find('\n');
  if (nl != std::string_view::npos) rest = rest.substr(0, nl);
  if (!rest.empty() && rest.back() == '\r') rest.remove_suffix(1);
  return rest;
}

std::string SourceLocation::str() const {
  if (!known()) return "";
  return file->name + ":" + std::to_string(line) + ":" + std::to_string(column);
}

std::string SourceLocation::file_line() const {
  if (!known()) return "";
  return file->name + ":" + std::to_string(line);
}

std::string Diagnostic::format() const {
  std::string out;
  if (location.known()) out += location.str() + ": ";
  out += std::string(severity) + ": " + message + "\n";
  if (location.known()) {
    std::string_view text = location.file->line(location.line);
    if (!text.empty()) {
      std::string shown;
      std::string caret;
      // Tabs are kept so the caret lines up under the same column in any editor.
      for (size_t i = 0; i < text.size(); ++i) {
        unsigned char ch = static_cast<unsigned char>(text[i]);
        shown += (ch < 0x20 && ch != '\t') ? ' ' : text[i];
      }
      int col = std::max(1, location.column);
      for (int i = 1; i < col && i - 1 < static_cast<int>(text.size()); ++i)
        caret += text[i - 1] == '\t' ? '\t' : ' ';
      caret += '^';
      for (int i = 1; i < location.length; ++i) caret += '~';
      out += "    " + shown + "\n    " + caret + "\n";
    }
  }
  for (const auto& n : notes) out += "    note: " + n + "\n";
  return out;
}

static std::string first_message(const std::vector<Diagnostic>& d) {
  return d.empty() ? std::string("diagram error") : (d.front().location.known() ? d.front().location.str() + ": " : "") + d.front().message;
}

DiagramError::DiagramError(std::vector<Diagnostic> diagnostics)
    : std::runtime_error(first_message(diagnostics)), diagnostics_(std::move(diagnostics)) {}

DiagramError::DiagramError(SourceLocation where, std::string message, std::vector<std::string> notes)
    : DiagramError(std::vector<Diagnostic>{{std::move(where), std::move(message), std::move(notes)}}) {}

std::string DiagramError::format() const {
  std::string out;
  for (const auto& d : diagnostics_) out += d.format();
  return out;
}

static std::string format_time(double t) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", t);
  return buf;
}

RunInterrupted::RunInterrupted(double time) : std::runtime_error("interrupted at t = " + std::to_string(time)), time_(time) {}

SimulationError::SimulationError(double time, std::string message, std::string block)
    : std::runtime_error("at t = " + format_time(time) + ": " + message), time_(time), block_(std::move(block)) {}

int describe_exception(std::exception_ptr e, std::string& message) {
  try {
    std::rethrow_exception(e);
  } catch (const DiagramError& error) {
    message = error.format();
    return exit_bad_input;
  } catch (const UsageError& error) {
    message = std::string("error: ") + error.what() + "\n";
    return exit_bad_input;
  } catch (const std::invalid_argument& error) {
    message = std::string("error: ") + error.what() + "\n";
    return exit_bad_input;
  } catch (const std::logic_error& error) {
    message = std::string("internal error: ") + error.what() +
              "\n  this is a bug in terminus, not in the diagram; please report it with the diagram and the command\n";
    return exit_internal_error;
  } catch (const std::exception& error) {
    message = std::string("error: ") + error.what() + "\n";
    return exit_simulation_failed;
  } catch (...) {
    message = "internal error: an unknown exception\n";
    return exit_internal_error;
  }
}

static size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diagonal = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

std::string closest_match(const std::string& word, const std::vector<std::string>& candidates) {
  std::string best;
  size_t best_distance = std::max<size_t>(2, word.size() / 3) + 1;
  for (const auto& c : candidates) {
    size_t d = edit_distance(word, c);
    if (d < best_distance) {
      best_distance = d;
      best = c;
    }
  }
  return best;
}

std::string did_you_mean(const std::string& hint) { return hint.empty() ? "" : "; did you mean '" + hint + "'?"; }

}  // namespace terminus
