#include "core/language/parser.hpp"

#include "core/language/lexer.hpp"

namespace terminus::language {

namespace {

struct SyntaxError {
  Diagnostic diagnostic;
};
struct TooManyErrors {};

class Parser {
 public:
  Parser(std::shared_ptr<const SourceFile> file, std::vector<Token> tokens, std::vector<Diagnostic>& errors,
         const ParseLimits& limits)
      : file_(std::move(file)), tokens_(std::move(tokens)), errors_(errors), limits_(limits) {}

  ExprPtr single_expression() {
    try {
      while (accept(TokenKind::newline)) {
      }
      ExprPtr e = expression();
      while (accept(TokenKind::newline)) {
      }
      if (!at(TokenKind::end_of_file)) fail(peek(), "expected the end of the value, found " + found(peek()));
      return e;
    } catch (const SyntaxError& e) {
      errors_.push_back(e.diagnostic);
      return nullptr;
    }
  }

  Program run() {
    Program p;
    p.file = file_;
    try {
      while (!at(TokenKind::end_of_file)) statement(p);
    } catch (const TooManyErrors&) {
      errors_.push_back({location(peek()), "too many errors; stopping here", {}});
    }
    return p;
  }

 private:
  // ---- tokens --------------------------------------------------------------
  const Token& peek() {
    if (!contexts_.empty() && contexts_.back() == '(')
      while (tokens_[pos_].kind == TokenKind::newline) ++pos_;
    return tokens_[pos_];
  }
  const Token& peek_next() {
    peek();
    size_t i = pos_ + 1;
    if (!contexts_.empty() && contexts_.back() == '(')
      while (i < tokens_.size() && tokens_[i].kind == TokenKind::newline) ++i;
    return tokens_[std::min(i, tokens_.size() - 1)];
  }
  bool at(TokenKind k) { return peek().kind == k; }
  bool at_keyword(const char* w) { return peek().kind == TokenKind::keyword && peek().text == w; }
  // "log X, E": a statement; "log(x)" or "log = ..." elsewhere are the function and a name.
  bool at_log_statement() {
    return peek().kind == TokenKind::identifier && peek().text == "log" && peek_next().kind != TokenKind::equals &&
           peek_next().kind != TokenKind::comma && !(peek_next().kind == TokenKind::left_paren && !peek_next().space_before);
  }
  const Token& take() {
    const Token& t = peek();
    if (t.kind != TokenKind::end_of_file) ++pos_;
    return t;
  }
  bool accept(TokenKind k) {
    if (!at(k)) return false;
    take();
    return true;
  }

  SourceLocation location(const Token& t) const {
    return {file_, t.line, t.column, static_cast<int>(std::max<size_t>(1, t.length))};
  }

  [[noreturn]] void fail(const Token& t, std::string message) { throw SyntaxError{{location(t), std::move(message), {}}}; }

  std::string found(const Token& t) {
    switch (t.kind) {
      case TokenKind::identifier: return "'" + t.text + "'";
      case TokenKind::keyword: return "keyword '" + t.text + "'";
      case TokenKind::number: return "number " + t.text;
      case TokenKind::string: return "a string";
      default: return describe(t.kind);
    }
  }

  const Token& expect(TokenKind k, const char* what) {
    if (!at(k)) fail(peek(), std::string("expected ") + what + ", found " + found(peek()));
    return take();
  }

  std::string expect_identifier(const char* what, SourceLocation* where = nullptr) {
    const Token& t = peek();
    if (t.kind == TokenKind::keyword) fail(t, "'" + t.text + "' is a keyword and cannot be used as " + what);
    if (t.kind != TokenKind::identifier) fail(t, std::string("expected ") + what + ", found " + found(t));
    if (where) *where = location(t);
    return take().text;
  }

  void end_of_statement() {
    if (accept(TokenKind::newline) || accept(TokenKind::semicolon) || at(TokenKind::end_of_file)) {
      accept(TokenKind::newline);
      return;
    }
    fail(peek(), "expected end of line, found " + found(peek()));
  }

  void record(const SyntaxError& e) {
    errors_.push_back(e.diagnostic);
    if (errors_.size() >= limits_.max_errors) throw TooManyErrors{};
    // Resume at the next line, outside any brackets.
    contexts_.clear();
    depth_ = 0;
    while (!at(TokenKind::end_of_file) && !at(TokenKind::newline)) take();
    accept(TokenKind::newline);
  }

  // ---- statements ----------------------------------------------------------
  void statement(Program& p) {
    try {
      if (accept(TokenKind::newline) || accept(TokenKind::semicolon)) return;
      if (at_keyword("param")) return param(p.params);
      if (at_keyword("use")) return use(p);
      if (at_log_statement()) return log(p);
      if (at_keyword("simulate")) return simulate(p);
      if (at_keyword("subsystem")) return subsystem(p);
      if (at_keyword("end")) fail(peek(), "'end' without a subsystem to close");
      if (at_keyword("as")) fail(peek(), "'as' belongs in a log statement: log expr as name");
      p.definitions.push_back(definition());
    } catch (const SyntaxError& e) {
      record(e);
    }
  }

  void param(std::vector<ParamDecl>& out) {
    take();
    ParamDecl d;
    d.name = expect_identifier("a parameter name", &d.location);
    expect(TokenKind::equals, "'=' after the parameter's name");
    d.value = expression();
    end_of_statement();
    out.push_back(std::move(d));
  }

  void use(Program& p) {
    const Token& kw = take();
    if (!at(TokenKind::string)) fail(peek(), "expected a file name in double quotes after 'use'");
    Use u{take().text, location(kw)};
    end_of_statement();
    p.uses.push_back(std::move(u));
  }

  void log(Program& p) {
    take();
    do {
      LogItem item;
      item.value = expression();
      if (at_keyword("as")) {
        take();
        item.alias = expect_identifier("a name after 'as'");
      }
      p.logs.push_back(std::move(item));
    } while (accept(TokenKind::comma));
    end_of_statement();
  }

  void simulate(Program& p) {
    take();
    do {
      Setting s;
      s.name = expect_identifier("a setting name (stop, solver, step, ...)", &s.location);
      expect(TokenKind::equals, "'=' after the setting's name");
      s.value = expression();
      p.settings.push_back(std::move(s));
    } while (accept(TokenKind::comma));
    end_of_statement();
  }

  void subsystem(Program& p) {
    const Token& kw = take();
    Subsystem s;
    s.location = location(kw);
    s.name = expect_identifier("the subsystem's name", &s.location);
    expect(TokenKind::left_paren, "'(' and the subsystem's inputs");
    contexts_.push_back('(');
    if (!at(TokenKind::semicolon) && !at(TokenKind::right_paren)) {
      do {
        SourceLocation where;
        s.inputs.push_back(expect_identifier("an input name", &where));
        s.input_locations.push_back(where);
      } while (accept(TokenKind::comma));
    }
    if (accept(TokenKind::semicolon)) {
      do {
        ParamDecl d;
        d.name = expect_identifier("a parameter name", &d.location);
        if (accept(TokenKind::equals)) d.value = expression();
        s.params.push_back(std::move(d));
      } while (accept(TokenKind::comma));
    }
    expect(TokenKind::right_paren, "')' after the subsystem's inputs and parameters");
    contexts_.pop_back();
    expect(TokenKind::arrow, "'->' and the subsystem's outputs");
    auto output = [&] {
      SourceLocation where;
      s.outputs.push_back(expect_identifier("an output name", &where));
      s.output_locations.push_back(where);
    };
    if (accept(TokenKind::left_paren)) {
      contexts_.push_back('(');
      do output(); while (accept(TokenKind::comma));
      expect(TokenKind::right_paren, "')' after the outputs");
      contexts_.pop_back();
    } else {
      output();
    }
    end_of_statement();
    for (;;) {
      if (at(TokenKind::end_of_file)) {
        errors_.push_back({s.location, "subsystem '" + s.name + "' is not closed with 'end'", {}});
        s.end_line = peek().line;
        break;
      }
      if (at_keyword("end")) {
        s.end_line = take().line;
        try {
          end_of_statement();
        } catch (const SyntaxError& e) {
          record(e);
        }
        break;
      }
      try {
        if (accept(TokenKind::newline) || accept(TokenKind::semicolon)) continue;
        if (at_keyword("subsystem")) fail(peek(), "subsystems cannot be defined inside subsystems; define it at the top level");
        if (at_keyword("param") || at_log_statement() || at_keyword("simulate") || at_keyword("use"))
          fail(peek(), "'" + peek().text + "' is not allowed inside a subsystem; parameters go in its header: subsystem " + s.name + "(inputs; parameters)");
        s.body.push_back(definition());
      } catch (const SyntaxError& e) {
        record(e);
      }
    }
    p.subsystems.push_back(std::move(s));
  }

  Definition definition() {
    Definition d;
    SourceLocation where;
    d.names.push_back(expect_identifier("a definition (name = expression)", &where));
    d.name_locations.push_back(where);
    while (accept(TokenKind::comma)) {
      d.names.push_back(expect_identifier("a name", &where));
      d.name_locations.push_back(where);
    }
    if (!at(TokenKind::equals)) {
      if (d.names.size() == 1 && (at(TokenKind::left_paren) || at(TokenKind::plus) || at(TokenKind::star)))
        fail(peek(), "expected '=': a statement defines a name, as in '" + d.names[0] + " = ...'");
      fail(peek(), "expected '=' after '" + d.names.back() + "', found " + found(peek()));
    }
    take();
    d.value = expression();
    end_of_statement();
    return d;
  }

  // ---- expressions -----------------------------------------------------------
  struct Depth {
    Parser& p;
    explicit Depth(Parser& parser, const Token& at) : p(parser) {
      if (++p.depth_ > p.limits_.max_nesting)
        p.fail(at, "expression nested too deeply (the limit is " + std::to_string(p.limits_.max_nesting) + ")");
    }
    ~Depth() { --p.depth_; }
  };

  ExprPtr node(Expr::Kind kind, const Token& t) {
    auto e = std::make_unique<Expr>();
    e->kind = kind;
    e->location = location(t);
    e->begin = t.offset;
    e->end = t.offset + t.length;
    return e;
  }
  ExprPtr operation(Expr::Kind kind, const Token& op, ExprPtr lhs, ExprPtr rhs) {
    auto e = node(kind, op);
    e->text = op.text;
    e->begin = lhs->begin;
    e->end = rhs ? rhs->end : op.offset + op.length;
    e->args.push_back(std::move(lhs));
    if (rhs) e->args.push_back(std::move(rhs));
    return e;
  }

  // A chain of operators nests the syntax tree; bound it so nothing recurses without limit.
  void check_chain(int n, const Token& op) {
    if (n >= limits_.max_operands)
      fail(op, "expression has more than " + std::to_string(limits_.max_operands) + " operators in a row");
  }

  bool in_matrix() const { return !contexts_.empty() && contexts_.back() == '['; }
  // Inside [ ], "a -b" is two elements and "a - b" one, as in MATLAB.
  bool starts_new_element(const Token& t) const {
    if (!in_matrix() || !t.space_before) return false;
    if (t.kind == TokenKind::plus || t.kind == TokenKind::minus) return !t.space_after;
    return t.kind == TokenKind::left_paren || t.kind == TokenKind::left_bracket;
  }

  // Comparisons bind loosest, below ranges (MATLAB's order), and chain from the left.
  ExprPtr expression() {
    Depth guard(*this, peek());
    ExprPtr lhs = range();
    for (int n = 0; at(TokenKind::relational); ++n) {
      const Token& op = take();
      check_chain(n, op);
      lhs = operation(Expr::Kind::binary, op, std::move(lhs), range());
    }
    return lhs;
  }

  ExprPtr range() {
    ExprPtr first = additive();
    if (!at(TokenKind::colon)) return first;
    const Token& op = take();
    ExprPtr second = additive();
    auto e = operation(Expr::Kind::range, op, std::move(first), std::move(second));
    if (accept(TokenKind::colon)) {
      ExprPtr third = additive();
      e->end = third->end;
      e->args.push_back(std::move(third));
    }
    return e;
  }

  ExprPtr additive() {
    ExprPtr lhs = multiplicative();
    for (int n = 0; (at(TokenKind::plus) || at(TokenKind::minus)) && !starts_new_element(peek()); ++n) {
      const Token& op = take();
      check_chain(n, op);
      lhs = operation(Expr::Kind::binary, op, std::move(lhs), multiplicative());
    }
    return lhs;
  }

  ExprPtr multiplicative() {
    ExprPtr lhs = unary();
    for (int n = 0; at(TokenKind::star) || at(TokenKind::slash) || at(TokenKind::backslash) || at(TokenKind::dot_star) ||
                    at(TokenKind::dot_slash);
         ++n) {
      const Token& op = take();
      check_chain(n, op);
      lhs = operation(Expr::Kind::binary, op, std::move(lhs), unary());
    }
    return lhs;
  }

  ExprPtr unary() {
    Depth guard(*this, peek());
    if (at(TokenKind::minus) || at(TokenKind::plus)) {
      const Token& op = take();
      ExprPtr operand = unary();
      auto e = node(Expr::Kind::unary, op);
      e->text = op.text;
      e->end = operand->end;
      e->args.push_back(std::move(operand));
      return e;
    }
    return power();
  }

  ExprPtr power() {
    ExprPtr lhs = postfix();
    for (int n = 0; at(TokenKind::caret) || at(TokenKind::dot_caret); ++n) {
      const Token& op = take();
      check_chain(n, op);
      lhs = operation(Expr::Kind::binary, op, std::move(lhs), power_operand());
    }
    return lhs;
  }
  ExprPtr power_operand() {
    Depth guard(*this, peek());
    if (at(TokenKind::minus) || at(TokenKind::plus)) {
      const Token& op = take();
      ExprPtr operand = power_operand();
      auto e = node(Expr::Kind::unary, op);
      e->text = op.text;
      e->end = operand->end;
      e->args.push_back(std::move(operand));
      return e;
    }
    return postfix();
  }

  ExprPtr postfix() {
    ExprPtr e = primary();
    for (;;) {
      const Token& t = peek();
      if (t.kind == TokenKind::left_paren && !starts_new_element(t)) {
        e = call(std::move(e));
      } else if (t.kind == TokenKind::dot && !t.space_before) {
        take();
        SourceLocation where;
        std::string field = expect_identifier("a name after '.'", &where);
        auto f = node(Expr::Kind::field, t);
        f->location = where;
        f->text = field;
        f->begin = e->begin;
        f->end = tokens_[pos_ - 1].offset + tokens_[pos_ - 1].length;
        f->args.push_back(std::move(e));
        e = std::move(f);
      } else if (t.kind == TokenKind::apostrophe || t.kind == TokenKind::dot_apostrophe) {
        const Token& op = take();
        e = operation(Expr::Kind::transpose, op, std::move(e), nullptr);
      } else {
        return e;
      }
    }
  }

  ExprPtr call(ExprPtr callee) {
    const Token& open = take();
    auto e = node(Expr::Kind::call, open);
    e->location = callee->location;
    e->begin = callee->begin;
    e->args.push_back(std::move(callee));
    e->arg_names.push_back("");
    e->arg_name_locations.push_back({});
    contexts_.push_back('(');
    if (!at(TokenKind::right_paren)) {
      do {
        if (at(TokenKind::identifier) && peek_next().kind == TokenKind::equals) {
          const Token& name = take();
          take();
          e->arg_names.push_back(name.text);
          e->arg_name_locations.push_back(location(name));
          e->args.push_back(expression());
        } else if (at(TokenKind::colon) &&
                   (peek_next().kind == TokenKind::comma || peek_next().kind == TokenKind::right_paren)) {
          e->arg_names.push_back("");
          e->arg_name_locations.push_back({});
          e->args.push_back(node(Expr::Kind::colon, take()));
        } else {
          if (e->arg_names.back() != "" && e->args.size() > 1)
            fail(peek(), "positional arguments must come before named ones (name = value)");
          e->arg_names.push_back("");
          e->arg_name_locations.push_back({});
          e->args.push_back(expression());
        }
      } while (accept(TokenKind::comma));
    }
    const Token& close = expect(TokenKind::right_paren, "')' to close the argument list");
    contexts_.pop_back();
    e->end = close.offset + 1;
    return e;
  }

  ExprPtr primary() {
    const Token& t = peek();
    switch (t.kind) {
      case TokenKind::number: {
        auto e = node(Expr::Kind::number, take());
        e->number = t.number;
        e->text = t.text;
        return e;
      }
      case TokenKind::string: {
        auto e = node(Expr::Kind::string, take());
        e->text = t.text;
        return e;
      }
      case TokenKind::identifier: {
        auto e = node(Expr::Kind::name, take());
        e->text = t.text;
        return e;
      }
      case TokenKind::left_paren: {
        take();
        contexts_.push_back('(');
        ExprPtr inner = expression();
        const Token& close = expect(TokenKind::right_paren, "')'");
        contexts_.pop_back();
        inner->begin = t.offset;
        inner->end = close.offset + 1;
        return inner;
      }
      case TokenKind::left_bracket: return matrix();
      case TokenKind::keyword:
        fail(t, "'" + t.text + "' is a keyword and cannot start an expression");
      case TokenKind::newline:
      case TokenKind::end_of_file:
        fail(t, "expected an expression, found " + found(t));
      default:
        fail(t, "expected an expression, found " + found(t));
    }
  }

  ExprPtr matrix() {
    const Token& open = take();
    auto e = node(Expr::Kind::matrix, open);
    contexts_.push_back('[');
    int in_row = 0;
    auto end_row = [&] {
      if (in_row > 0) e->row_sizes.push_back(in_row);
      in_row = 0;
    };
    for (;;) {
      if (at(TokenKind::right_bracket)) break;
      if (at(TokenKind::end_of_file) || at(TokenKind::equals)) fail(open, "'[' is not closed");
      if (accept(TokenKind::semicolon) || accept(TokenKind::newline)) {
        end_row();
        continue;
      }
      if (accept(TokenKind::comma)) {
        if (in_row == 0) fail(tokens_[pos_ - 1], "expected a matrix element before ','");
        if (at(TokenKind::comma) || at(TokenKind::right_bracket) || at(TokenKind::semicolon))
          fail(peek(), "expected a matrix element after ','");
        continue;
      }
      e->args.push_back(expression());
      ++in_row;
      if (!(at(TokenKind::comma) || at(TokenKind::semicolon) || at(TokenKind::newline) || at(TokenKind::right_bracket) ||
            peek().space_before))
        fail(peek(), "expected ',', ';' or ']' in a matrix, found " + found(peek()));
    }
    end_row();
    const Token& close = take();
    contexts_.pop_back();
    e->end = close.offset + 1;
    return e;
  }

  std::shared_ptr<const SourceFile> file_;
  std::vector<Token> tokens_;
  std::vector<Diagnostic>& errors_;
  const ParseLimits& limits_;
  size_t pos_ = 0;
  std::vector<char> contexts_;  // '(' and '[' currently open
  int depth_ = 0;
};

}  // namespace

ExprPtr parse_expression(const std::shared_ptr<const SourceFile>& file, std::vector<Diagnostic>& errors) {
  ParseLimits limits;
  const size_t before = errors.size();
  std::vector<Token> tokens = tokenize(file, errors);
  if (errors.size() > before) return nullptr;
  return Parser(file, std::move(tokens), errors, limits).single_expression();
}

Program parse(const std::shared_ptr<const SourceFile>& file, std::vector<Diagnostic>& errors, const ParseLimits& limits) {
  if (file->text.size() > limits.max_file_bytes) {
    Diagnostic too_large;
    too_large.location = SourceLocation{file, 1, 1, 1};
    too_large.message = "file is " + std::to_string(file->text.size()) + " bytes; the limit is " + std::to_string(limits.max_file_bytes);
    errors.push_back(std::move(too_large));
    Program p;
    p.file = file;
    return p;
  }
  const size_t before = errors.size();
  std::vector<Token> tokens = tokenize(file, errors, limits.max_errors);
  if (errors.size() - before >= limits.max_errors) {
    errors.push_back({errors.back().location, "too many errors; stopping here", {}});
    Program p;
    p.file = file;
    return p;
  }
  return Parser(file, std::move(tokens), errors, limits).run();
}

}  // namespace terminus::language
