// Hover, completion, signature help and the outline (features.hpp).
#include "lsp/features.hpp"

#include "core/language/builtins.hpp"
#include "core/registry.hpp"
#include "core/settings.hpp"
#include "core/solvers/solver.hpp"
#include "lsp/protocol.hpp"

#include <algorithm>
#include <sstream>

namespace terminus::lsp {

using nlohmann::json;

namespace {

// LSP's CompletionItemKind and SymbolKind numbers (LSP 3.17).
enum CompletionKind { completion_function = 3, completion_field = 5, completion_variable = 6, completion_module = 9,
                      completion_property = 10, completion_keyword = 14, completion_constant = 21 };
enum OutlineKind { outline_module = 2, outline_function = 12, outline_variable = 13, outline_constant = 14, outline_event = 24 };

std::string source_text(const language::Expr* e, const SourceLocation& where) {
  if (!e || !where.file) return "";
  return where.file->text.substr(e->begin, e->end - e->begin);
}

// The comment lines just above a line: a subsystem's documentation.
std::string comments_above(const SourceLocation& where) {
  std::vector<std::string> lines;
  for (int l = where.line - 1; l >= 1; --l) {
    std::string text(where.file->line(l));
    const size_t first = text.find_first_not_of(" \t");
    if (first == std::string::npos || (text[first] != '#' && text[first] != '%')) break;
    lines.push_back(text.substr(std::min(text.size(), first + 2)));
  }
  std::string out;
  for (auto it = lines.rbegin(); it != lines.rend(); ++it) out += *it + "\n";
  return out;
}

std::string place_text(const SourceLocation& where) { return where.file_line(); }

std::string symbol_markdown(const Document& d, int id) {
  const Symbol& s = d.symbols()[id];
  std::ostringstream out;
  switch (s.kind) {
    case SymbolKind::signal: {
      const std::string type = Document::callee(s.value);
      out << "**" << s.name << "**: signal";
      if (!type.empty())
        out << ", `" << type << "` " << (BlockRegistry::instance().has(type) ? "block" : language::find_builtin(type) ? "built-in" : "output");
      const std::string shapes = d.shapes(id);
      out << "\n\nshape: " << (shapes.empty() ? "unknown (the file does not compile yet)" : shapes);
      break;
    }
    case SymbolKind::param: {
      out << "**" << s.name << "**: param = `" << source_text(s.value, s.where) << "`";
      const std::string value = d.param_value(s.name);
      if (!value.empty() && value != source_text(s.value, s.where)) out << "\n\nvalue: `" << value << "`";
      break;
    }
    case SymbolKind::subsystem_param:
      out << "**" << s.name << "**: parameter of subsystem `" << s.container << "`";
      if (s.value) out << ", default `" << source_text(s.value, s.where) << "`";
      break;
    case SymbolKind::input: out << "**" << s.name << "**: input of subsystem `" << s.container << "`"; break;
    case SymbolKind::subsystem:
      out << "```tdl\n" << s.where.file->line(s.where.line) << "\n```\n\n" << comments_above(s.where);
      break;
  }
  out << "\n\ndefined at " << place_text(s.where);
  if (s.kind == SymbolKind::signal || s.kind == SymbolKind::param)
    out << "\n\n```tdl\n" << s.where.file->line(s.where.line) << "\n```";
  return out.str();
}

std::string setting_markdown(const std::string& name) {
  const Setting* s = find_setting(name);
  if (!s) return "";
  std::string out = "**" + name + "** (setting): " + s->help;
  if (s->kind == SettingKind::choice) out += "\n\none of: " + s->choice_list();
  if (s->kind == SettingKind::solver) {
    out += "\n\none of:";
    for (const SolverInfo* solver : SolverRegistry::instance().all()) out += " `" + solver->name + "`";
  }
  return out;
}

std::string solver_markdown(const std::string& name) {
  const SolverInfo* s = SolverRegistry::instance().find(name);
  if (!s) return "";
  std::string out = "**" + s->name + "** (solver): " + s->summary + "\n\norder " + std::to_string(s->order) +
                    (s->adaptive ? ", adaptive" : ", fixed step") + (s->implicit ? ", implicit" : ", explicit");
  if (!s->settings.empty()) {
    out += "; reads";
    for (const auto& setting : s->settings) out += " `" + setting + "`";
  }
  return out;
}

std::string builtin_markdown(const std::string& name) {
  const language::Builtin* b = language::find_builtin(name);
  return b ? "```tdl\n" + std::string(b->signature) + "\n```\n\n" + std::string(b->summary) : "";
}

json item(const std::string& label, int kind, const std::string& detail, const std::string& insert = "") {
  json j{{"label", label}, {"kind", kind}, {"detail", detail}};
  if (!insert.empty()) j["insertText"] = insert;
  return j;
}

}  // namespace

std::string block_markdown(const std::string& type) {
  const BlockDoc& doc = BlockRegistry::instance().doc(type);
  std::ostringstream out;
  out << "**" << doc.name << "** (block, " << doc.family << "): " << doc.summary << "\n\n";
  if (!doc.formula.empty()) out << doc.formula << "\n\n";
  auto ports = [&](const char* what, const std::vector<PortDoc>& list) {
    if (list.empty()) return;
    out << what << ":\n";
    for (const auto& p : list) out << "- `" << p.name << "`: " << p.description << "\n";
    out << "\n";
  };
  ports("inputs", doc.inputs);
  ports("outputs", doc.outputs);
  if (!doc.params.empty()) {
    out << "parameters:\n";
    for (const auto& p : doc.params)
      out << "- `" << p.name << "`" << (p.default_value.empty() ? " (required)" : " = " + p.default_value) << ": " << p.description << "\n";
    out << "\n";
  }
  if (!doc.derivative_rule.empty()) out << "der(): " << doc.derivative_rule << "\n";
  return out.str();
}

json hover(const Document& d, int line, int column) {
  const Occurrence* o = d.at(line, column);
  if (!o) return nullptr;
  std::string text;
  if (o->symbol >= 0) text = symbol_markdown(d, o->symbol);
  else if (!o->block_param.empty()) {
    for (const auto& p : BlockRegistry::instance().doc(o->block).params)
      if (p.name == o->block_param)
        text = "**" + p.name + "**: parameter of `" + o->block + "`" + (p.default_value.empty() ? " (required)" : ", default " + p.default_value) +
               "\n\n" + p.description;
    if (text.empty() && o->block_param == sample_time_parameter().name)
      text = "**" + o->block_param + "**: " + sample_time_parameter().description;
  } else if (!o->block.empty()) text = block_markdown(o->block);
  else if (!o->builtin.empty()) text = builtin_markdown(o->builtin);
  else if (!o->setting.empty()) text = setting_markdown(o->setting);
  else if (!o->solver.empty()) text = solver_markdown(o->solver);
  if (text.empty()) return nullptr;
  return {{"contents", {{"kind", "markdown"}, {"value", text}}}, {"range", range(o->where)}};
}

json completion(const Document& d, int line, int column) {
  json items = json::array();
  const std::string before = d.text_before(line, column);
  std::istringstream words(before);
  std::string first;
  words >> first;
  if (first == "simulate") {
    // After `solver =`, the solvers; else the settings.
    const size_t comma = before.find_last_of(",");
    const std::string last = before.substr(comma == std::string::npos ? 0 : comma + 1);
    if (last.find("solver") != std::string::npos && last.find('=') != std::string::npos) {
      for (const SolverInfo* s : SolverRegistry::instance().all()) items.push_back(item(s->name, completion_constant, s->summary));
    } else {
      for (const Setting& s : settings_table()) items.push_back(item(s.name, completion_property, s.help, std::string(s.name) + " = "));
    }
    return {{"isIncomplete", false}, {"items", items}};
  }
  if (auto call = d.call_at(line, column); call && BlockRegistry::instance().has(call->callee)) {
    std::vector<ParamDoc> params = BlockRegistry::instance().doc(call->callee).params;
    params.push_back(sample_time_parameter());
    for (const auto& p : params)
      items.push_back(item(p.name, completion_field, (p.default_value.empty() ? "required" : "= " + p.default_value) + ": " + p.description,
                           p.name + " = "));
  } else if (call) {
    for (const int id : d.in_scope(line)) {
      const Symbol& s = d.symbols()[id];
      if (s.kind == SymbolKind::subsystem && s.name == call->callee)
        for (const auto& p : s.subsystem->params) items.push_back(item(p.name, completion_field, "parameter of " + s.name, p.name + " = "));
    }
  }
  for (const int id : d.in_scope(line)) {
    const Symbol& s = d.symbols()[id];
    const int kind = s.kind == SymbolKind::subsystem ? completion_module : s.kind == SymbolKind::signal || s.kind == SymbolKind::input ? completion_variable
                                                                                                                                    : completion_constant;
    const std::string detail = s.kind == SymbolKind::subsystem ? std::string(s.where.file->line(s.where.line))
                               : s.kind == SymbolKind::param ? "param = " + d.param_value(s.name)
                                                             : d.shapes(id);
    items.push_back(item(s.name, kind, detail));
  }
  for (const auto& name : BlockRegistry::instance().names())
    items.push_back(item(name, completion_function, BlockRegistry::instance().doc(name).summary));
  for (const auto& b : language::builtins) items.push_back(item(std::string(b.name), completion_function, std::string(b.signature)));
  for (const char* keyword : {"param", "use", "log", "simulate", "subsystem", "end", "as"}) items.push_back(item(keyword, completion_keyword, "keyword"));
  items.push_back(item("t", completion_variable, "the simulation time"));
  return {{"isIncomplete", false}, {"items", items}};
}

json signature_help(const Document& d, int line, int column) {
  const auto call = d.call_at(line, column);
  if (!call) return nullptr;
  std::string label, doc;
  json parameters = json::array();
  auto add = [&](const std::string& p) {
    const int begin = static_cast<int>(label.size());
    label += (label.back() == '(' ? "" : ", ") + p;
    parameters.push_back({{"label", {begin + (label[begin] == ',' ? 2 : 0), static_cast<int>(label.size())}}});
  };
  if (BlockRegistry::instance().has(call->callee)) {
    const BlockDoc& b = BlockRegistry::instance().doc(call->callee);
    label = b.name + "(";
    for (const auto& p : b.inputs) add(p.name);
    for (const auto& p : b.params) add(p.name + (p.default_value.empty() ? "" : " = " + p.default_value));
    label += ")";
    doc = b.summary;
  } else {
    for (const int id : d.in_scope(line)) {
      const Symbol& s = d.symbols()[id];
      if (s.kind != SymbolKind::subsystem || s.name != call->callee) continue;
      label = s.name + "(";
      for (const auto& in : s.subsystem->inputs) add(in);
      for (const auto& p : s.subsystem->params) add(p.name);
      label += ")";
      doc = comments_above(s.where);
    }
    if (const language::Builtin* b = language::find_builtin(call->callee)) {
      label = b->signature;
      doc = b->summary;
    }
  }
  if (label.empty()) return nullptr;
  json signature{{"label", label}, {"documentation", {{"kind", "markdown"}, {"value", doc}}}};
  if (!parameters.empty()) signature["parameters"] = parameters;
  return {{"signatures", json::array({signature})}, {"activeSignature", 0},
          {"activeParameter", std::min<int>(call->argument, std::max<int>(0, static_cast<int>(parameters.size()) - 1))}};
}

json document_symbols(const Document& d) {
  json out = json::array();
  auto symbol = [&](const std::string& name, int kind, const SourceLocation& where, const std::string& detail) {
    return json{{"name", name}, {"kind", kind}, {"detail", detail}, {"range", range(where)}, {"selectionRange", range(where)}};
  };
  std::map<std::string, json> subsystems;
  for (size_t i = 0; i < d.symbols().size(); ++i) {
    const Symbol& s = d.symbols()[i];
    if (!s.where.file || s.where.file->name != d.path()) continue;
    if (s.kind == SymbolKind::subsystem) {
      json j = symbol(s.name, outline_module, s.where, "subsystem");
      j["children"] = json::array();
      subsystems[s.name] = j;
    }
  }
  for (size_t i = 0; i < d.symbols().size(); ++i) {
    const Symbol& s = d.symbols()[i];
    if (!s.where.file || s.where.file->name != d.path() || s.kind == SymbolKind::subsystem) continue;
    const int kind = s.kind == SymbolKind::signal ? outline_variable : outline_constant;
    const std::string detail = s.kind == SymbolKind::param ? "param" : s.kind == SymbolKind::input ? "input" : s.kind == SymbolKind::subsystem_param ? "parameter" : Document::callee(s.value);
    json j = symbol(s.name, kind, s.where, detail);
    if (!s.container.empty() && subsystems.count(s.container)) subsystems[s.container]["children"].push_back(j);
    else out.push_back(j);
  }
  for (auto& [name, j] : subsystems) out.push_back(j);
  const language::Program& p = d.programs().front();
  for (const auto& l : p.logs)
    out.push_back(symbol("log " + (l.alias.empty() ? source_text(l.value.get(), l.value->location) : l.alias), outline_event, l.value->location, "log"));
  if (!p.settings.empty()) out.push_back(symbol("simulate", outline_function, p.settings.front().location, "settings"));
  return out;
}

}  // namespace terminus::lsp
