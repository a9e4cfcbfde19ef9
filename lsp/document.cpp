// An open diagram file's names and their uses (document.hpp).
#include "lsp/document.hpp"

#include "core/language/builtins.hpp"
#include "core/language/lexer.hpp"
#include "core/registry.hpp"
#include "core/settings.hpp"

#include <algorithm>
#include <sstream>

namespace terminus::lsp {

using language::Expr;

bool same_place(const SourceLocation& a, const SourceLocation& b) {
  return a.file && b.file && a.line == b.line && a.column == b.column && a.file->name == b.file->name;
}

namespace {

}  // namespace

Document::Document(std::string path, std::string text, const language::LoadOptions& options)
    : path_(std::move(path)), text_(std::move(text)), analysis_(language::analyse_diagram_text(path_, text_, options)) {
  diagnostics_ = analysis_.diagnostics;
  // The compiler's own checks (shapes, loops) where the file lowered without an error; the
  // diagram is lowered again for the names' shapes if it does not compile.
  if (diagnostics_.empty() && analysis_.loaded) {
    try {
      compiled_ = compile(std::move(analysis_.loaded->diagram), analysis_.loaded->settings.compile);
      for (const Diagnostic& note : compiled_->notes()) diagnostics_.push_back(note);
    } catch (const DiagramError& e) {
      diagnostics_ = e.diagnostics();
      analysis_.loaded = language::analyse_diagram_text(path_, text_, options).loaded;
    }
  }
  for (size_t i = 0; i < analysis_.programs.size(); ++i)
    for (const auto& s : analysis_.programs[i].subsystems)
      if (!subsystems_.count(s.name)) subsystems_[s.name] = add({SymbolKind::subsystem, s.name, s.location, "", nullptr, &s});
  for (size_t i = analysis_.programs.size(); i-- > 0;) index_program(analysis_.programs[i], i == 0);
}

int Document::add(Symbol s) {
  symbols_.push_back(std::move(s));
  const int id = static_cast<int>(symbols_.size()) - 1;
  occurrences_.push_back({symbols_.back().where, id});
  return id;
}

void Document::index_program(const language::Program& p, bool top_level) {
  for (const auto& s : p.subsystems) {
    index_subsystem(s);
    if (top_level) subsystem_spans_.push_back({s.location.line, s.end_line, subsystems_.at(s.name)});
  }
  if (!top_level) return;  // a used file gives its subsystems only
  Scope scope;
  for (const auto& d : p.params) {
    scope.names[d.name] = add({SymbolKind::param, d.name, d.location, "", d.value.get()});
    top_level_.push_back(scope.names[d.name]);
  }
  for (const auto& d : p.definitions)
    for (size_t i = 0; i < d.names.size(); ++i) {
      scope.names[d.names[i]] = add({SymbolKind::signal, d.names[i], d.name_locations[i], "", d.value.get()});
      top_level_.push_back(scope.names[d.names[i]]);
    }
  for (const auto& d : p.params)
    if (d.value) walk(*d.value, scope);
  for (const auto& d : p.definitions) walk(*d.value, scope);
  for (const auto& l : p.logs) walk(*l.value, scope);
  for (const auto& s : p.settings) {
    Occurrence o{s.location};
    o.setting = s.name;
    occurrences_.push_back(o);
    if (s.value->kind == Expr::Kind::name && s.name == "solver") {
      Occurrence v{s.value->location};
      v.solver = s.value->text;
      occurrences_.push_back(v);
    } else {
      walk(*s.value, scope);
    }
  }
}

void Document::index_subsystem(const language::Subsystem& s) {
  Scope scope;
  for (size_t i = 0; i < s.inputs.size(); ++i) scope.names[s.inputs[i]] = add({SymbolKind::input, s.inputs[i], s.input_locations[i], s.name});
  for (const auto& d : s.params) {
    scope.names[d.name] = add({SymbolKind::subsystem_param, d.name, d.location, s.name, d.value.get()});
    subsystem_params_.try_emplace({s.name, d.name}, scope.names[d.name]);
  }
  for (const auto& d : s.body)
    for (size_t i = 0; i < d.names.size(); ++i)
      scope.names[d.names[i]] = add({SymbolKind::signal, d.names[i], d.name_locations[i], s.name, d.value.get()});
  for (size_t i = 0; i < s.outputs.size(); ++i)
    if (auto it = scope.names.find(s.outputs[i]); it != scope.names.end()) occurrences_.push_back({s.output_locations[i], it->second});
  for (const auto& d : s.params)
    if (d.value) walk(*d.value, scope);
  for (const auto& d : s.body) walk(*d.value, scope);
}

void Document::walk(const Expr& e, const Scope& scope, bool callee) {
  switch (e.kind) {
    case Expr::Kind::name: {
      if (auto it = scope.names.find(e.text); it != scope.names.end()) {
        occurrences_.push_back({e.location, it->second});
      } else if (callee) {
        Occurrence o{e.location};
        if (auto sub = subsystems_.find(e.text); sub != subsystems_.end()) o.symbol = sub->second;
        else if (BlockRegistry::instance().has(e.text)) o.block = e.text;
        else if (language::find_builtin(e.text)) o.builtin = e.text;
        if (o.symbol >= 0 || !o.block.empty() || !o.builtin.empty()) occurrences_.push_back(o);
      }
      return;
    }
    case Expr::Kind::call: {
      const Expr& f = *e.args[0];
      walk(f, scope, true);
      const bool named_callee = f.kind == Expr::Kind::name && !scope.names.count(f.text);
      const auto sub = named_callee ? subsystems_.find(f.text) : subsystems_.end();
      for (size_t i = 1; i < e.args.size(); ++i) {
        if (!e.arg_names[i].empty() && named_callee) {
          Occurrence o{e.arg_name_locations[i]};
          if (sub != subsystems_.end()) {
            if (auto p = subsystem_params_.find({f.text, e.arg_names[i]}); p != subsystem_params_.end()) o.symbol = p->second;
          } else if (BlockRegistry::instance().has(f.text)) {
            o.block = f.text;
            o.block_param = e.arg_names[i];
          }
          if (o.symbol >= 0 || !o.block.empty()) occurrences_.push_back(o);
        }
        walk(*e.args[i], scope);
      }
      return;
    }
    default:
      for (const auto& a : e.args)
        if (a) walk(*a, scope);
  }
}

const Occurrence* Document::at(int line, int column, const std::string& file) const {
  const std::string& name = file.empty() ? path_ : file;
  for (const auto& o : occurrences_)
    if (o.where.file && o.where.file->name == name && o.where.line == line && column >= o.where.column &&
        column < o.where.column + std::max(1, o.where.length))
      return &o;
  return nullptr;
}

std::vector<SourceLocation> Document::references(int symbol) const {
  std::vector<SourceLocation> out{symbols_.at(symbol).where};
  for (const auto& o : occurrences_)
    if (o.symbol == symbol && !same_place(o.where, out[0])) out.push_back(o.where);
  return out;
}

std::vector<int> Document::in_scope(int line) const {
  std::vector<int> out = top_level_;
  for (const auto& span : subsystem_spans_)
    if (line > span.first_line && line < span.last_line) {
      out.clear();
      const std::string& sub = symbols_[span.symbol].name;
      for (size_t i = 0; i < symbols_.size(); ++i)
        if (symbols_[i].container == sub && symbols_[i].kind != SymbolKind::subsystem) out.push_back(static_cast<int>(i));
      break;
    }
  for (const auto& [name, id] : subsystems_) out.push_back(id);
  return out;
}

std::string Document::callee(const Expr* value) {
  if (!value || value->kind != Expr::Kind::call || value->args[0]->kind != Expr::Kind::name) return "";
  return value->args[0]->text;
}

std::string Document::shapes(int symbol) const {
  const Symbol& s = symbols_.at(symbol);
  if (s.kind != SymbolKind::signal) return "";
  const Diagram* diagram = compiled_ ? &compiled_->diagram() : analysis_.loaded ? &analysis_.loaded->diagram : nullptr;
  const std::vector<language::DefinedName>* names = analysis_.loaded ? &analysis_.loaded->names : nullptr;
  if (!diagram || !names) return "";
  if (!s.container.empty() && std::none_of(names->begin(), names->end(), [&](const auto& n) { return same_place(n.where, s.where); }))
    return "set by each instance; none in this file";
  std::string out;
  for (const auto& n : *names) {
    if (!same_place(n.where, s.where)) continue;
    // A derivative has its signal's shape; the compiler keeps only the signals something reads
    // (der(t, 8) that nothing uses is not compiled), so others are inferred from the diagram.
    SignalRef value = n.signal;
    value.order = 0;
    std::optional<Shape> shape;
    try {
      if (compiled_) shape = compiled_->shape(value);
    } catch (const std::out_of_range&) {
    }
    if (!shape) shape = diagram->shape_so_far(value);
    std::string text = shape ? std::to_string(shape->rows) + "x" + std::to_string(shape->cols) + (shape->sparse ? " sparse" : "") : "unknown";
    if (!out.empty()) out += ", ";
    out += n.instance.empty() ? text : "in " + n.instance.substr(0, n.instance.size() - 1) + ": " + text;
  }
  return out;
}

std::string Document::param_value(const std::string& name) const {
  if (!analysis_.loaded) return "";
  auto it = analysis_.loaded->params.find(name);
  if (it == analysis_.loaded->params.end()) return "";
  if (const auto* text = std::get_if<std::string>(&it->second)) return "\"" + *text + "\"";
  const Matrix& m = std::get<Matrix>(it->second);
  if (m.size() > 16) return std::to_string(m.rows()) + "x" + std::to_string(m.cols());
  std::ostringstream out;
  out.precision(17);
  if (m.size() != 1) out << "[";
  for (Index r = 0; r < m.rows(); ++r)
    for (Index c = 0; c < m.cols(); ++c) out << m(r, c) << (c + 1 < m.cols() ? " " : r + 1 < m.rows() ? "; " : "");
  if (m.size() != 1) out << "]";
  return out.str();
}

size_t Document::offset_of(int line, int column) const {
  size_t offset = 0;
  for (int l = 1; l < line && offset < text_.size(); ++l) {
    const size_t eol = text_.find('\n', offset);
    if (eol == std::string::npos) return text_.size();
    offset = eol + 1;
  }
  return std::min(text_.size(), offset + static_cast<size_t>(std::max(0, column - 1)));
}

std::optional<CallContext> Document::call_at(int line, int column) const {
  auto file = std::make_shared<const SourceFile>(SourceFile{path_, text_.substr(0, offset_of(line, column))});
  std::vector<Diagnostic> ignored;
  const std::vector<language::Token> tokens = language::tokenize(file, ignored, 1 << 20);
  struct Open {
    size_t token;
    int commas;
  };
  std::vector<Open> open;
  for (size_t i = 0; i < tokens.size(); ++i) {
    const auto k = tokens[i].kind;
    if (k == language::TokenKind::left_paren || k == language::TokenKind::left_bracket) open.push_back({i, 0});
    else if ((k == language::TokenKind::right_paren || k == language::TokenKind::right_bracket) && !open.empty()) open.pop_back();
    else if (k == language::TokenKind::comma && !open.empty()) ++open.back().commas;
    else if (k == language::TokenKind::newline && (open.empty() || tokens[open.back().token].kind != language::TokenKind::left_paren)) open.clear();
  }
  while (!open.empty()) {
    const size_t t = open.back().token;
    if (tokens[t].kind == language::TokenKind::left_paren && t > 0 && tokens[t - 1].kind == language::TokenKind::identifier)
      return CallContext{tokens[t - 1].text, open.back().commas};
    if (tokens[t].kind == language::TokenKind::left_bracket) return std::nullopt;
    open.pop_back();
  }
  return std::nullopt;
}

std::string Document::text_before(int line, int column) const {
  const size_t begin = offset_of(line, 1);
  const size_t end = std::min(offset_of(line, column), std::min(text_.find('\n', begin), text_.size()));
  return text_.substr(begin, end - begin);
}

}  // namespace terminus::lsp
