// The canonical layout (format.hpp). The file is parsed first, so only text that means a
// diagram is laid out; then its tokens are written again, statement by statement, with the
// spacing below and the comments and line breaks read from the text between tokens.
#include "core/language/format.hpp"
#include "core/language/lexer.hpp"
#include "core/language/parser.hpp"

#include <algorithm>
#include <memory>

namespace terminus::language {

namespace {

constexpr int body_indent = 2;           // a subsystem's statements
constexpr int continuation_indent = 4;   // a line continued by ... outside any bracket
constexpr int comment_gap = 2;           // spaces before a trailing comment, at least
constexpr int comment_alignment_span = 16;  // trailing comments align while their code ends this close

bool is(const Token& t, TokenKind k) { return t.kind == k; }

// What ends a value for the layout: the lexer's operands and a string (so a + or - after a
// string is spaced as an operator, never taken for a sign).
bool ends_value(const Token& t) { return ends_operand(t) || t.kind == TokenKind::string; }

bool spaced_operator(TokenKind k) {
  return k == TokenKind::plus || k == TokenKind::minus || k == TokenKind::relational || k == TokenKind::equals ||
         k == TokenKind::arrow || k == TokenKind::backslash;  // a solve, M \ b, stands apart
}

bool tight_operator(TokenKind k) {
  return k == TokenKind::star || k == TokenKind::slash || k == TokenKind::caret ||
         k == TokenKind::dot_star || k == TokenKind::dot_slash || k == TokenKind::dot_caret || k == TokenKind::colon;
}

// What lies between two tokens besides spaces: comments, and `...` continuations (each with
// the text after it on its line, which the lexer skips).
struct Gap {
  std::vector<std::string> continuations;
  std::string comment;  // a comment that runs to the end of the line (before a newline token)
};

std::string trimmed(std::string_view s) {
  const size_t b = s.find_first_not_of(" \t\r");
  if (b == std::string_view::npos) return "";
  const size_t e = s.find_last_not_of(" \t\r");
  return std::string(s.substr(b, e - b + 1));
}

Gap read_gap(std::string_view text) {
  Gap g;
  for (size_t i = 0; i < text.size();) {
    if (text.compare(i, 3, "...") == 0) {
      const size_t eol = std::min(text.find('\n', i), text.size());
      g.continuations.push_back(trimmed(text.substr(i + 3, eol - i - 3)));
      i = eol + 1;
    } else if (text[i] == '#' || text[i] == '%') {
      const size_t eol = std::min(text.find('\n', i), text.size());
      g.comment = trimmed(text.substr(i, eol - i));
      i = eol;
    } else {
      ++i;
    }
  }
  return g;
}

// The spaces between two tokens of a statement (none or one).
int spacing(const Token& a, const Token& b, bool a_unary, bool b_unary, bool in_matrix, bool log_statement) {
  const TokenKind ak = a.kind, bk = b.kind;
  if (bk == TokenKind::comma || bk == TokenKind::semicolon || bk == TokenKind::right_paren || bk == TokenKind::right_bracket) return 0;
  if (ak == TokenKind::left_paren || ak == TokenKind::left_bracket) return 0;
  if (ak == TokenKind::comma || ak == TokenKind::semicolon) return 1;
  if (a_unary) return 0;
  if (!b_unary && (spaced_operator(bk) || tight_operator(bk))) return spaced_operator(bk) ? 1 : 0;
  if (spaced_operator(ak)) return 1;
  if (tight_operator(ak)) return 0;
  if (bk == TokenKind::apostrophe || bk == TokenKind::dot_apostrophe || bk == TokenKind::dot || ak == TokenKind::dot) return 0;
  if ((bk == TokenKind::left_paren || bk == TokenKind::left_bracket) && ends_value(a)) {
    // Inside [ ], "a (b)" is two elements; `log (x)` at a statement's start logs, `log(x)` is the function.
    return (in_matrix || log_statement) && b.space_before ? 1 : 0;
  }
  return 1;
}

// A + or - that is a sign: where no operand ends before it, or inside [ ] where a space
// before it and none after make it start an element ("[a -b]").
bool is_sign(const std::vector<Token>& tokens, size_t i, size_t first, bool in_matrix) {
  const Token& t = tokens[i];
  if (!is(t, TokenKind::plus) && !is(t, TokenKind::minus)) return false;
  size_t before = i;  // inside ( ), a line break is nothing: look past it
  while (before > first && !in_matrix && is(tokens[before - 1], TokenKind::newline)) --before;
  return before == first || !ends_value(tokens[before - 1]) || (in_matrix && t.space_before && !t.space_after);
}

enum class Kind { blank, comment, definition, param, other };

// One line of the file's top level: a statement (or several joined by ;), a comment or nothing.
struct Item {
  size_t begin = 0, end = 0;  // tokens, without the newline that ends the item
  Kind kind = Kind::blank;
  int indent = 0;
  std::string comment;  // a comment line, or the statement's trailing comment
  std::vector<std::string> lines;  // as written, without the trailing comment
  int equals_column = -1;          // of the = that aligns, as written with no padding
};

class Formatter {
 public:
  Formatter(const std::string& text, std::vector<Token> tokens) : text_(text), tokens_(std::move(tokens)) {}

  std::string run() {
    split();
    for (auto& item : items_) render(item, -1);
    align_equals();
    align_comments_and_write();
    return out_;
  }

 private:
  std::string_view between(size_t a, size_t b) const {  // the text between tokens a and b
    const size_t from = a == npos ? 0 : tokens_[a].offset + tokens_[a].length;
    return std::string_view(text_).substr(from, tokens_[b].offset - from);
  }

  // Items end at newline tokens outside brackets; the depth counts ( and [.
  void split() {
    int depth = 0, indent = 0;
    size_t begin = 0;
    for (size_t i = 0; i < tokens_.size(); ++i) {
      const Token& t = tokens_[i];
      if (is(t, TokenKind::left_paren) || is(t, TokenKind::left_bracket)) ++depth;
      if (is(t, TokenKind::right_paren) || is(t, TokenKind::right_bracket)) --depth;
      const bool last = is(t, TokenKind::end_of_file);
      if (!(is(t, TokenKind::newline) && depth == 0) && !last) continue;
      Item item;
      item.begin = begin;
      item.end = i;
      const Gap gap = read_gap(between(i == begin ? (begin == 0 ? npos : begin - 1) : i - 1, i));
      item.comment = gap.comment;
      if (begin == i) {
        item.kind = item.comment.empty() ? Kind::blank : Kind::comment;
      } else {
        const Token& first = tokens_[begin];
        if (is(first, TokenKind::keyword) && first.text == "end") indent = 0;
        item.kind = classify(begin, i);
      }
      item.indent = indent;
      if (begin != i && is(tokens_[begin], TokenKind::keyword) && tokens_[begin].text == "subsystem") indent = body_indent;
      if (!(last && item.kind == Kind::blank)) items_.push_back(std::move(item));
      begin = i + 1;
    }
  }

  Kind classify(size_t begin, size_t end) const {
    int depth = 0;
    for (size_t i = begin; i < end; ++i) {
      const Token& t = tokens_[i];
      if (is(t, TokenKind::left_paren) || is(t, TokenKind::left_bracket)) ++depth;
      if (is(t, TokenKind::right_paren) || is(t, TokenKind::right_bracket)) --depth;
      if (depth == 0 && is(t, TokenKind::semicolon)) return Kind::other;  // statements joined by ;
    }
    const Token& first = tokens_[begin];
    if (is(first, TokenKind::keyword)) return first.text == "param" ? Kind::param : Kind::other;
    for (size_t i = begin; i < end; ++i) {
      if (is(tokens_[i], TokenKind::equals)) return i > begin ? Kind::definition : Kind::other;
      if (!is(tokens_[i], TokenKind::identifier) && !is(tokens_[i], TokenKind::comma)) return Kind::other;
    }
    return Kind::other;
  }

  // Writes an item's statement into its lines; pads before its aligning = to reach `equals_at`.
  void render(Item& item, int equals_at) {
    item.lines.clear();
    if (item.kind == Kind::blank || item.kind == Kind::comment) return;
    std::string line(item.indent, ' ');
    struct Open {
      TokenKind kind;
      size_t column;
    };
    std::vector<Open> open;
    bool aligned = false, break_pending = false;
    const bool aligns = item.kind == Kind::definition || item.kind == Kind::param;
    auto continuation_column = [&] { return open.empty() ? item.indent + continuation_indent : static_cast<int>(open.back().column); };
    auto new_line = [&] {
      item.lines.push_back(line);
      line.assign(continuation_column(), ' ');
    };
    size_t prev = npos;  // the previous token written
    bool prev_unary = false;
    for (size_t i = item.begin; i < item.end; ++i) {
      const Token& t = tokens_[i];
      const Gap gap = read_gap(between(i == 0 ? npos : i - 1, i));
      if (i == item.begin) {
        for (const auto& c : gap.continuations)
          if (!c.empty()) item.lines.push_back(std::string(item.indent, ' ') + "... " + c);
      } else if (!gap.continuations.empty()) {
        bool first = true;
        for (const auto& c : gap.continuations) {
          if (first || !c.empty()) {
            if (!first) line += "...";
            line += first ? " ..." : "";
            if (!c.empty()) line += " " + c;
            new_line();
          }
          first = false;
        }
        break_pending = false;
        prev = npos;  // a continued line starts at its column
      }
      if (is(t, TokenKind::newline)) {  // inside brackets: the line goes on below
        if (!gap.comment.empty()) {
          if (line.find_first_not_of(' ') != std::string::npos) line.append(comment_gap, ' ');
          line += gap.comment;
          new_line();
          break_pending = false;
        } else if (line.find_first_not_of(' ') != std::string::npos) {
          break_pending = true;
        }
        prev = npos;
        continue;
      }
      if (break_pending) {
        new_line();
        break_pending = false;
      }
      const bool in_matrix = !open.empty() && open.back().kind == TokenKind::left_bracket;
      const bool unary = is_sign(tokens_, i, item.begin, in_matrix);
      if (prev != npos) {
        const bool log_statement = prev == item.begin && tokens_[prev].text == "log";
        if (aligns && !aligned && is(t, TokenKind::equals) && open.empty()) {
          aligned = true;
          item.equals_column = static_cast<int>(line.size()) + 1;
          line.append(std::max(1, equals_at - static_cast<int>(line.size())), ' ');
        } else {
          line.append(spacing(tokens_[prev], t, prev_unary, unary, in_matrix, log_statement), ' ');
        }
      }
      line.append(text_, t.offset, t.length);
      if (is(t, TokenKind::left_paren) || is(t, TokenKind::left_bracket)) open.push_back({t.kind, line.size()});
      if ((is(t, TokenKind::right_paren) || is(t, TokenKind::right_bracket)) && !open.empty()) open.pop_back();
      prev = i;
      prev_unary = unary;
    }
    item.lines.push_back(line);
  }

  // Consecutive definitions (and consecutive params) at one indent put their = in one column.
  void align_equals() {
    for (size_t i = 0; i < items_.size();) {
      const Kind k = items_[i].kind;
      size_t j = i + 1;
      if (k == Kind::definition || k == Kind::param) {
        int column = items_[i].equals_column;
        while (j < items_.size() && items_[j].kind == k && items_[j].indent == items_[i].indent)
          column = std::max(column, items_[j++].equals_column);
        if (j - i > 1)
          for (size_t m = i; m < j; ++m) render(items_[m], column);
      }
      i = j;
    }
  }

  // Trailing comments of consecutive statements share a column, two spaces past the longest of
  // their lines, as long as the lines end within comment_alignment_span columns of each other.
  void align_comments_and_write() {
    bool blank = true;  // no blank line at the start, nor two in a row
    for (size_t i = 0; i < items_.size();) {
      Item& item = items_[i];
      if (item.kind == Kind::blank) {
        if (!blank) out_ += '\n';
        blank = true;
        ++i;
        continue;
      }
      blank = false;
      if (item.kind == Kind::comment) {
        out_ += std::string(item.indent, ' ') + item.comment + '\n';
        ++i;
        continue;
      }
      size_t j = i;
      size_t shortest = std::string::npos, longest = 0;
      while (j < items_.size() && items_[j].kind != Kind::blank && items_[j].kind != Kind::comment && !items_[j].comment.empty()) {
        const size_t width = items_[j].lines.back().size();
        if (std::max(longest, width) - std::min(shortest, width) > comment_alignment_span) break;
        shortest = std::min(shortest, width);
        longest = std::max(longest, width);
        ++j;
      }
      if (j == i) j = i + 1;
      for (size_t m = i; m < j; ++m) {
        Item& s = items_[m];
        for (size_t l = 0; l + 1 < s.lines.size(); ++l) out_ += s.lines[l] + '\n';
        std::string last = s.lines.back();
        if (!s.comment.empty()) last += std::string(std::max(longest, last.size()) - last.size() + comment_gap, ' ') + s.comment;
        out_ += last + '\n';
      }
      i = j;
    }
    while (out_.size() >= 2 && out_[out_.size() - 1] == '\n' && out_[out_.size() - 2] == '\n') out_.pop_back();
  }

  static constexpr size_t npos = static_cast<size_t>(-1);
  const std::string& text_;
  std::vector<Token> tokens_;
  std::vector<Item> items_;
  std::string out_;
};

}  // namespace

std::optional<std::string> format_diagram(const std::string& name, const std::string& text, std::vector<Diagnostic>& errors) {
  auto file = std::make_shared<const SourceFile>(SourceFile{name, text});
  const size_t before = errors.size();
  parse(file, errors);
  if (errors.size() > before) return std::nullopt;
  std::vector<Token> tokens = tokenize(file, errors);
  return Formatter(file->text, std::move(tokens)).run();
}

std::string canonical_expression(const std::string& text) {
  auto file = std::make_shared<const SourceFile>(SourceFile{"", text});
  std::vector<Diagnostic> errors;
  const std::vector<Token> tokens = tokenize(file, errors);
  std::string out;
  std::vector<TokenKind> open;
  std::optional<Token> prev;
  bool prev_sign = false;
  for (size_t i = 0; i < tokens.size() && !is(tokens[i], TokenKind::end_of_file); ++i) {
    Token t = tokens[i];
    const bool in_matrix = !open.empty() && open.back() == TokenKind::left_bracket;
    if (is(t, TokenKind::newline)) {  // a row's end inside [ ]; a line's inside ( )
      if (!in_matrix || !prev || is(*prev, TokenKind::semicolon) || is(*prev, TokenKind::left_bracket)) continue;
      t.kind = TokenKind::semicolon;
    }
    const bool sign = is_sign(tokens, i, 0, in_matrix);
    if (prev) out.append(spacing(*prev, t, prev_sign, sign, in_matrix, false), ' ');
    out += is(tokens[i], TokenKind::newline) ? std::string(";") : text.substr(t.offset, t.length);
    if (is(t, TokenKind::left_paren) || is(t, TokenKind::left_bracket)) open.push_back(t.kind);
    if ((is(t, TokenKind::right_paren) || is(t, TokenKind::right_bracket)) && !open.empty()) open.pop_back();
    prev = t;
    prev_sign = sign;
  }
  return out;
}

std::optional<std::string> format_markdown(const std::string& name, const std::string& text, std::vector<Diagnostic>& errors) {
  auto whole = std::make_shared<const SourceFile>(SourceFile{name, text});
  std::string out, block;
  int block_line = 0, line_number = 0;
  bool in_block = false, ok = true;
  for (size_t begin = 0; begin < text.size();) {
    const size_t end = std::min(text.find('\n', begin), text.size());
    const std::string line = text.substr(begin, end - begin);
    ++line_number;
    begin = end + 1;
    const bool fence = trimmed(line).rfind("```", 0) == 0;
    if (in_block && fence) {
      std::vector<Diagnostic> found;
      if (auto formatted = format_diagram(name, block, found)) {
        out += *formatted;
      } else {
        for (auto& d : found) {
          d.location.file = whole;
          d.location.line += block_line;
          errors.push_back(std::move(d));
        }
        out += block;
        ok = false;
      }
      in_block = false;
      out += line + (end < text.size() ? "\n" : "");
      continue;
    }
    if (in_block) {
      block += line + "\n";
      continue;
    }
    out += line + (end < text.size() ? "\n" : "");
    if (trimmed(line) == "```tdl") {
      in_block = true;
      block.clear();
      block_line = line_number;
    }
  }
  if (in_block) {
    Diagnostic open_block;
    open_block.location = SourceLocation{whole, block_line, 1, 6};
    open_block.message = "```tdl block is not closed";
    errors.push_back(std::move(open_block));
    return std::nullopt;
  }
  if (!ok) return std::nullopt;
  return out;
}

}  // namespace terminus::language
