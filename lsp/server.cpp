// The server's lifecycle, its open documents and the requests that reach across them
// (definition, references, rename); what is said about one place is in features.cpp.
#include "lsp/server.hpp"

#include "core/language/format.hpp"
#include "core/language/lexer.hpp"
#include "lsp/document.hpp"
#include "lsp/features.hpp"
#include "lsp/json_rpc.hpp"
#include "lsp/protocol.hpp"

#include <filesystem>
#include <map>
#include <memory>
#include <ostream>
#include <regex>
#include <set>
#include <tuple>

namespace terminus::lsp {

using nlohmann::json;

namespace {

// JSON-RPC's error codes, and LSP's.
enum ErrorCode { parse_error = -32700, invalid_request = -32600, method_not_found = -32601, invalid_params = -32602,
                 internal_error = -32603, server_not_initialized = -32002 };

struct RequestError {
  int code;
  std::string message;
};

int severity(const Diagnostic& d) {
  const std::string s = d.severity;
  return s == "error" ? 1 : s == "warning" ? 2 : 3;
}

class Server {
 public:
  explicit Server(std::ostream& out) : out_(out) {}

  // False once `exit` has come.
  bool handle(const json& message) {
    const bool request = message.is_object() && message.contains("id");
    try {
      const json& name = message.is_object() && message.contains("method") ? message["method"] : json();
      if (!name.is_string()) {
        // A response from the client (to nothing the server asked) is ignored; anything else is refused.
        if (!(message.is_object() && request && (message.contains("result") || message.contains("error"))))
          error(request ? message["id"] : json(), invalid_request, "a message without a method");
        return true;
      }
      const std::string method = name;
      if (method == "exit") return false;
      if (!initialized_ && method != "initialize") {
        if (request) throw RequestError{server_not_initialized, "the server is not initialized yet"};
        return true;
      }
      const json params = message.contains("params") ? message["params"] : json::object();
      json result = dispatch(method, params, request);
      if (request) reply(message["id"], result);
    } catch (const RequestError& e) {
      if (request) error(message["id"], e.code, e.message);
    } catch (const json::exception& e) {
      if (request) error(message["id"], invalid_params, e.what());
    } catch (const std::exception& e) {
      if (request) error(message["id"], internal_error, e.what());
    }
    return true;
  }

  bool shut_down() const { return shut_down_; }
  void framing_error(const std::string& why) { error(nullptr, parse_error, why); }

 private:
  json dispatch(const std::string& method, const json& params, bool request) {
    if (method == "initialize") return initialize();
    if (method == "initialized" || method == "$/setTrace" || method == "textDocument/didSave") return nullptr;
    if (method == "shutdown") {
      shut_down_ = true;
      return nullptr;
    }
    if (method == "textDocument/didOpen") {
      open(params.at("textDocument").at("uri"), params.at("textDocument").at("text"));
      return nullptr;
    }
    if (method == "textDocument/didChange") {
      const json& changes = params.at("contentChanges");
      if (!changes.empty()) open(params.at("textDocument").at("uri"), changes.back().at("text"));
      return nullptr;
    }
    if (method == "textDocument/didClose") {
      const std::string uri = params.at("textDocument").at("uri");
      documents_.erase(uri);
      options_.open_files.erase(language::canonical_path(path_of(uri)));
      notify("textDocument/publishDiagnostics", {{"uri", uri}, {"diagnostics", json::array()}});
      reanalyse_users(uri);  // they read the file from disk again
      return nullptr;
    }
    if (!request) return nullptr;  // a notification the server does not use
    if (method == "textDocument/formatting") return formatting(params);
    if (method == "textDocument/codeAction") return quick_fixes(params);
    if (method == "workspace/symbol") return workspace_symbols(params.value("query", ""));
    if (method == "textDocument/documentSymbol") return document_symbols(document(params));
    static const std::set<std::string> at_a_place{"textDocument/hover", "textDocument/completion", "textDocument/signatureHelp",
                                                  "textDocument/definition", "textDocument/references", "textDocument/rename"};
    if (!at_a_place.count(method)) throw RequestError{method_not_found, "the server does not handle " + method};
    const Document& d = document(params);
    const auto [line, column] = place(d.text(), params.at("position"));
    if (method == "textDocument/hover") return hover(d, line, column);
    if (method == "textDocument/completion") return completion(d, line, column);
    if (method == "textDocument/signatureHelp") return signature_help(d, line, column);
    if (method == "textDocument/definition") return definition(d, line, column);
    if (method == "textDocument/references") return references(d, line, column, params.value("context", json::object()).value("includeDeclaration", true));
    return rename(d, line, column, params.at("newName"));
  }

  json initialize() {
    initialized_ = true;
    return {{"capabilities",
             {{"textDocumentSync", {{"openClose", true}, {"change", 1}}},
              {"hoverProvider", true},
              {"definitionProvider", true},
              {"referencesProvider", true},
              {"renameProvider", true},
              {"documentSymbolProvider", true},
              {"documentFormattingProvider", true},
              {"codeActionProvider", {{"codeActionKinds", {"quickfix"}}}},
              {"workspaceSymbolProvider", true},
              {"completionProvider", {{"triggerCharacters", {"(", ",", "="}}}},
              {"signatureHelpProvider", {{"triggerCharacters", {"(", ","}}}}}},
            {"serverInfo", {{"name", "terminus"}, {"version", TERMINUS_VERSION}}}};
  }

  // A document's text as the editor has it, for the open documents that use it, which are
  // analysed again with it.
  void open(const std::string& uri, const std::string& text) {
    options_.open_files[language::canonical_path(path_of(uri))] = text;
    analyse(uri, text);
    reanalyse_users(uri);
  }

  // Whether a `use` of the document (or of a file it uses) names the file, found or not: where
  // it is looked for, beside the using file or in the library path.
  bool uses(const Document& d, const std::string& file) const {
    for (const auto& p : d.programs())
      for (const auto& u : p.uses) {
        std::vector<std::filesystem::path> folders{std::filesystem::path(p.file->name).parent_path()};
        for (const auto& folder : options_.library_path) folders.emplace_back(folder);
        for (const auto& folder : folders)
          if (language::canonical_path((folder / u.path).string()) == file) return true;
      }
    return false;
  }

  void reanalyse_users(const std::string& uri) {
    const std::string changed = language::canonical_path(path_of(uri));
    std::vector<std::pair<std::string, std::string>> users;
    for (const auto& [other, d] : documents_)
      if (other != uri && uses(*d, changed)) users.emplace_back(other, d->text());
    for (const auto& [other, text] : users) analyse(other, text);
  }

  // A failure of the analysis itself (not the diagram's mistakes, which are diagnostics) is
  // told as a diagnostic too: a notification has no answer to carry an error.
  void analyse(const std::string& uri, const std::string& text) {
    try {
      documents_[uri] = std::make_unique<Document>(path_of(uri), text, options_);
    } catch (const std::exception& e) {
      documents_.erase(uri);
      json j{{"range", range({})}, {"severity", 1}, {"source", "terminus"}, {"message", std::string("internal error: ") + e.what()}};
      notify("textDocument/publishDiagnostics", {{"uri", uri}, {"diagnostics", json::array({j})}});
      return;
    }
    publish(uri, *documents_[uri]);
  }

  // Problems in the document where they are; a problem in a file it uses at its first `use`.
  void publish(const std::string& uri, const Document& d) {
    json list = json::array();
    const auto& uses = d.programs().front().uses;
    for (const Diagnostic& diagnostic : d.diagnostics()) {
      std::string message = diagnostic.message;
      for (const auto& note : diagnostic.notes) message += "\n" + note;
      SourceLocation where = diagnostic.location;
      if (where.known() && where.file->name != d.path()) {
        message = "in " + where.str() + ": " + message;
        const std::string problem = where.file->name;
        where = uses.empty() ? SourceLocation{} : uses.front().location;
        for (const auto& u : uses)  // the use that names the file, where one does directly
          if ((std::filesystem::path(d.path()).parent_path() / u.path).lexically_normal() == problem) where = u.location;
      }
      json j{{"range", range(where)}, {"severity", severity(diagnostic)}, {"source", "terminus"}, {"message", message}};
      if (!diagnostic.replacement.empty() && where.file && where.file->name == d.path())
        j["data"] = {{"replacement", diagnostic.replacement}};
      list.push_back(j);
    }
    notify("textDocument/publishDiagnostics", {{"uri", uri}, {"diagnostics", list}});
  }

  const Document& document(const json& params) {
    const std::string uri = params.at("textDocument").at("uri");
    auto it = documents_.find(uri);
    if (it == documents_.end()) throw RequestError{invalid_params, uri + " is not open"};
    return *it->second;
  }

  static json location(const SourceLocation& where) { return {{"uri", uri_of(where.file->name)}, {"range", range(where)}}; }

  json definition(const Document& d, int line, int column) {
    const Occurrence* o = d.at(line, column);
    if (!o || o->symbol < 0) return nullptr;
    return location(d.symbols()[o->symbol].where);
  }

  json references(const Document& d, int line, int column, bool with_definition) {
    const Occurrence* o = d.at(line, column);
    if (!o || o->symbol < 0) return nullptr;
    json out = json::array();
    const auto places = d.references(o->symbol);
    for (size_t i = with_definition ? 0 : 1; i < places.size(); ++i) out.push_back(location(places[i]));
    return out;
  }

  // Every use in the open documents that see the same definition (the file and its open users).
  json rename(const Document& d, int line, int column, const std::string& name) {
    const Occurrence* o = d.at(line, column);
    if (!o || o->symbol < 0) throw RequestError{invalid_params, "nothing to rename here"};
    if (!std::regex_match(name, std::regex("[A-Za-z_][A-Za-z0-9_]*")) || language::is_keyword(name) || name == "t")
      throw RequestError{invalid_params, "'" + name + "' is not a name a diagram can define"};
    const SourceLocation defined = d.symbols()[o->symbol].where;
    std::map<std::string, std::set<std::pair<int, int>>> seen;
    json changes = json::object();
    for (const auto& [uri, other] : documents_)
      for (size_t s = 0; s < other->symbols().size(); ++s) {
        if (!same_place(other->symbols()[s].where, defined)) continue;
        for (const auto& where : other->references(static_cast<int>(s))) {
          const std::string target = uri_of(where.file->name);
          if (!seen[target].insert({where.line, where.column}).second) continue;
          changes[target].push_back({{"range", range(where)}, {"newText", name}});
        }
      }
    return {{"changes", changes}};
  }

  // A quick fix for each of the request's diagnostics that carries one (a misspelt name's
  // closest match, from the compiler): its range replaced.
  json quick_fixes(const json& params) {
    const std::string uri = params.at("textDocument").at("uri");
    document(params);  // the document must be open
    json actions = json::array();
    for (const auto& diagnostic : params.value("context", json::object()).value("diagnostics", json::array())) {
      if (!diagnostic.contains("data") || !diagnostic["data"].contains("replacement")) continue;
      const std::string replacement = diagnostic["data"]["replacement"];
      actions.push_back({{"title", "Replace with '" + replacement + "'"},
                         {"kind", "quickfix"},
                         {"diagnostics", json::array({diagnostic})},
                         {"isPreferred", true},
                         {"edit", {{"changes", {{uri, json::array({{{"range", diagnostic.at("range")}, {"newText", replacement}}})}}}}}});
    }
    return actions;
  }

  // The names the open documents and the files they use define, those holding the query's
  // characters in order (as editors match), case aside; each once.
  json workspace_symbols(const std::string& query) {
    auto matches = [&](const std::string& name) {
      size_t at = 0;
      for (char c : name)
        if (at < query.size() && std::tolower(static_cast<unsigned char>(c)) == std::tolower(static_cast<unsigned char>(query[at]))) ++at;
      return at == query.size();
    };
    json out = json::array();
    std::set<std::tuple<std::string, int, int>> seen;
    for (const auto& [uri, d] : documents_)
      for (const Symbol& s : d->symbols()) {
        if (!s.where.file || !matches(s.name) || !seen.insert({s.where.file->name, s.where.line, s.where.column}).second) continue;
        const int kind = s.kind == SymbolKind::subsystem ? 2 : s.kind == SymbolKind::signal ? 13 : 14;  // module, variable, constant
        json j{{"name", s.name}, {"kind", kind}, {"location", location(s.where)}};
        if (!s.container.empty()) j["containerName"] = s.container;
        out.push_back(j);
      }
    return out;
  }

  json formatting(const json& params) {
    const Document& d = document(params);
    std::vector<Diagnostic> errors;
    const auto formatted = language::format_diagram(d.path(), d.text(), errors);
    if (!formatted) throw RequestError{invalid_params, "the file does not parse: " + errors.front().message};
    if (*formatted == d.text()) return json::array();
    int lines = 0;
    for (char c : d.text()) lines += c == '\n';
    return json::array({{{"range", {{"start", {{"line", 0}, {"character", 0}}}, {"end", {{"line", lines + 1}, {"character", 0}}}}},
                         {"newText", *formatted}}});
  }

  void reply(const json& id, const json& result) { write_message(out_, {{"jsonrpc", "2.0"}, {"id", id}, {"result", result}}); }
  void error(const json& id, int code, const std::string& message) {
    write_message(out_, {{"jsonrpc", "2.0"}, {"id", id}, {"error", {{"code", code}, {"message", message}}}});
  }
  void notify(const std::string& method, const json& params) {
    write_message(out_, {{"jsonrpc", "2.0"}, {"method", method}, {"params", params}});
  }

  std::ostream& out_;
  bool initialized_ = false, shut_down_ = false;
  language::LoadOptions options_;
  std::map<std::string, std::unique_ptr<Document>> documents_;
};

}  // namespace

int serve(std::istream& in, std::ostream& out) {
  Server server(out);
  for (;;) {
    std::optional<json> message;
    try {
      message = read_message(in);
    } catch (const FramingError& e) {
      server.framing_error(e.what());
      continue;
    }
    if (!message) return 1;  // the client went away without `exit`
    if (!server.handle(*message)) return server.shut_down() ? 0 : 1;
  }
}

}  // namespace terminus::lsp
