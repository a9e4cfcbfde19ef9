#include "core/language/lexer.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>

namespace terminus::language {

const char* describe(TokenKind k) {
  switch (k) {
    case TokenKind::identifier: return "a name";
    case TokenKind::number: return "a number";
    case TokenKind::string: return "a string";
    case TokenKind::keyword: return "a keyword";
    case TokenKind::plus: return "'+'";
    case TokenKind::relational: return "a comparison";
    case TokenKind::minus: return "'-'";
    case TokenKind::star: return "'*'";
    case TokenKind::slash: return "'/'";
    case TokenKind::backslash: return "'\\'";
    case TokenKind::caret: return "'^'";
    case TokenKind::dot_star: return "'.*'";
    case TokenKind::dot_slash: return "'./'";
    case TokenKind::dot_caret: return "'.^'";
    case TokenKind::apostrophe: return "'''";
    case TokenKind::dot_apostrophe: return "'.''";
    case TokenKind::left_paren: return "'('";
    case TokenKind::right_paren: return "')'";
    case TokenKind::left_bracket: return "'['";
    case TokenKind::right_bracket: return "']'";
    case TokenKind::comma: return "','";
    case TokenKind::semicolon: return "';'";
    case TokenKind::equals: return "'='";
    case TokenKind::dot: return "'.'";
    case TokenKind::arrow: return "'->'";
    case TokenKind::colon: return "':'";
    case TokenKind::newline: return "end of line";
    case TokenKind::end_of_file: return "end of file";
  }
  return "a token";
}

bool ends_operand(const Token& t) {
  switch (t.kind) {
    case TokenKind::identifier: case TokenKind::number: case TokenKind::right_paren:
    case TokenKind::right_bracket: case TokenKind::apostrophe: case TokenKind::dot_apostrophe:
      return true;
    case TokenKind::keyword: return t.text == "end";
    default: return false;
  }
}

bool is_keyword(const std::string& w) { return std::find(keywords.begin(), keywords.end(), w) != keywords.end(); }

namespace {

class Lexer {
 public:
  Lexer(const std::shared_ptr<const SourceFile>& file, std::vector<Diagnostic>& errors, size_t max_errors)
      : file_(file), text_(file->text), errors_(errors), max_errors_(errors.size() + max_errors) {}

  std::vector<Token> run() {
    std::vector<Token> out;
    bool space = false;
    while (pos_ < text_.size() && errors_.size() < max_errors_) {
      char ch = text_[pos_];
      if (ch == ' ' || ch == '\t' || ch == '\r') {
        advance();
        space = true;
        continue;
      }
      if (ch == '#' || ch == '%') {
        while (pos_ < text_.size() && text_[pos_] != '\n') advance();
        continue;
      }
      if (ch == '.' && text_.compare(pos_, 3, "...") == 0) {  // MATLAB line continuation
        while (pos_ < text_.size() && text_[pos_] != '\n') advance();
        if (pos_ < text_.size()) advance();
        space = true;
        continue;
      }
      Token t;
      t.line = line_;
      t.column = column_;
      t.offset = pos_;
      t.space_before = space;
      space = false;
      if (!lex_one(t, out)) continue;
      t.length = pos_ - t.offset;
      if (!out.empty() && out.back().kind != TokenKind::newline) out.back().space_after = t.space_before;
      out.push_back(std::move(t));
    }
    Token eof;
    eof.kind = TokenKind::end_of_file;
    eof.line = line_;
    eof.column = column_;
    eof.offset = pos_;
    out.push_back(eof);
    return out;
  }

 private:
  void advance() {
    if (text_[pos_] == '\n') {
      ++line_;
      column_ = 1;
    } else {
      ++column_;
    }
    ++pos_;
  }
  char peek(size_t ahead = 0) const { return pos_ + ahead < text_.size() ? text_[pos_ + ahead] : '\0'; }

  void error(const Token& t, size_t length, std::string message) {
    errors_.push_back({{file_, t.line, t.column, static_cast<int>(std::max<size_t>(1, length))}, std::move(message), {}});
  }

  // Can the previous token end an operand, so that ' is a transpose?
  static bool ends_operand(const std::vector<Token>& out) { return !out.empty() && language::ends_operand(out.back()); }

  bool lex_one(Token& t, const std::vector<Token>& out) {
    const char ch = peek();
    if (ch == '\n') {
      advance();
      t.kind = TokenKind::newline;
      return true;
    }
    if (std::isalpha(static_cast<unsigned char>(ch)) || ch == '_') {
      while (std::isalnum(static_cast<unsigned char>(peek())) || peek() == '_') advance();
      t.text = text_.substr(t.offset, pos_ - t.offset);
      t.kind = is_keyword(t.text) ? TokenKind::keyword : TokenKind::identifier;
      if (t.text.size() > 256) error(t, t.text.size(), "name longer than 256 characters");
      return true;
    }
    if (std::isdigit(static_cast<unsigned char>(ch)) || (ch == '.' && std::isdigit(static_cast<unsigned char>(peek(1))))) {
      while (std::isdigit(static_cast<unsigned char>(peek()))) advance();
      if (peek() == '.' && !(peek(1) == '*' || peek(1) == '/' || peek(1) == '^' || peek(1) == '\'')) {
        advance();
        while (std::isdigit(static_cast<unsigned char>(peek()))) advance();
      }
      if ((peek() == 'e' || peek() == 'E') &&
          (std::isdigit(static_cast<unsigned char>(peek(1))) ||
           ((peek(1) == '+' || peek(1) == '-') && std::isdigit(static_cast<unsigned char>(peek(2)))))) {
        advance();
        if (peek() == '+' || peek() == '-') advance();
        while (std::isdigit(static_cast<unsigned char>(peek()))) advance();
      }
      t.kind = TokenKind::number;
      t.text = text_.substr(t.offset, pos_ - t.offset);
      auto r = std::from_chars(t.text.data(), t.text.data() + t.text.size(), t.number);
      if (r.ec != std::errc() || !std::isfinite(t.number)) error(t, t.text.size(), "number '" + t.text + "' is out of range");
      if (std::isalpha(static_cast<unsigned char>(peek())) || peek() == '_') {
        size_t start = pos_;
        while (std::isalnum(static_cast<unsigned char>(peek())) || peek() == '_') advance();
        error(t, pos_ - t.offset, "malformed number '" + text_.substr(t.offset, pos_ - t.offset) + "'");
        (void)start;
      }
      return true;
    }
    if (ch == '"') {
      advance();
      std::string value;
      while (pos_ < text_.size() && peek() != '"' && peek() != '\n') {
        if (peek() == '\\' && (peek(1) == '"' || peek(1) == '\\')) advance();
        value += peek();
        advance();
      }
      if (peek() != '"') {
        error(t, pos_ - t.offset, "string is not closed before the end of the line");
        return false;
      }
      advance();
      t.kind = TokenKind::string;
      t.text = value;
      return true;
    }
    auto two = [&](char next, TokenKind k2, TokenKind k1) {
      advance();
      if (peek() == next) {
        advance();
        t.kind = k2;
      } else {
        t.kind = k1;
      }
    };
    switch (ch) {
      case '+': advance(); t.kind = TokenKind::plus; break;
      case '-': two('>', TokenKind::arrow, TokenKind::minus); break;
      case '*': advance(); t.kind = TokenKind::star; break;
      case '/': advance(); t.kind = TokenKind::slash; break;
      case '\\': advance(); t.kind = TokenKind::backslash; break;
      case '^': advance(); t.kind = TokenKind::caret; break;
      case '(': advance(); t.kind = TokenKind::left_paren; break;
      case ')': advance(); t.kind = TokenKind::right_paren; break;
      case '[': advance(); t.kind = TokenKind::left_bracket; break;
      case ']': advance(); t.kind = TokenKind::right_bracket; break;
      case ',': advance(); t.kind = TokenKind::comma; break;
      case ';': advance(); t.kind = TokenKind::semicolon; break;
      case '=': two('=', TokenKind::relational, TokenKind::equals); break;
      case '<':
      case '>': two('=', TokenKind::relational, TokenKind::relational); break;
      case '~':
        advance();
        if (peek() != '=') {
          error(t, 1, "unexpected character '~': the only operator with it is ~= (not equal)");
          return false;
        }
        advance();
        t.kind = TokenKind::relational;
        break;
      case ':': advance(); t.kind = TokenKind::colon; break;
      case '\'':
        if (!ends_operand(out) || t.space_before) {
          advance();
          error(t, 1, "unexpected ''': strings use double quotes, and a transpose follows its operand directly");
          return false;
        }
        advance();
        t.kind = TokenKind::apostrophe;
        break;
      case '.':
        advance();
        if (peek() == '*') { advance(); t.kind = TokenKind::dot_star; }
        else if (peek() == '/') { advance(); t.kind = TokenKind::dot_slash; }
        else if (peek() == '^') { advance(); t.kind = TokenKind::dot_caret; }
        else if (peek() == '\'') { advance(); t.kind = TokenKind::dot_apostrophe; }
        else t.kind = TokenKind::dot;
        break;
      default: {
        // One error for a run of bad bytes (a binary file gives one message, not thousands).
        size_t start = pos_;
        while (pos_ < text_.size() && !is_token_start(peek())) advance();
        if (pos_ == start) advance();
        unsigned char c = static_cast<unsigned char>(ch);
        char buf[64];
        if (c >= 0x20 && c < 0x7f)
          std::snprintf(buf, sizeof buf, "unexpected character '%c'", ch);
        else
          std::snprintf(buf, sizeof buf, "unexpected byte 0x%02x (is this a text file?)", c);
        error(t, pos_ - start, buf);
        return false;
      }
    }
    t.text = text_.substr(t.offset, pos_ - t.offset);
    return true;
  }

  static bool is_token_start(char c) {
    unsigned char u = static_cast<unsigned char>(c);
    return std::isalnum(u) || u == '_' || u == ' ' || u == '\t' || u == '\n' || u == '\r' ||
           std::string_view("+-*/\\^()[],;=:.'\"#%<>~").find(c) != std::string_view::npos;
  }

  std::shared_ptr<const SourceFile> file_;
  const std::string& text_;
  std::vector<Diagnostic>& errors_;
  size_t max_errors_;
  size_t pos_ = 0;
  int line_ = 1, column_ = 1;
};

}  // namespace

std::vector<Token> tokenize(const std::shared_ptr<const SourceFile>& file, std::vector<Diagnostic>& errors, size_t max_errors) {
  return Lexer(file, errors, max_errors).run();
}

}  // namespace terminus::language
