// Reading a diagram file and, recursively, the files it uses; then the lowering.
#include "core/language/lowerer.hpp"
#include "core/provenance.hpp"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>

namespace terminus::language {

namespace {

std::string read_file(const std::string& path, size_t limit, bool& ok, std::string& why) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    ok = false;
    why = "is a directory";
    return {};
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    ok = false;
    why = "cannot be opened";
    return {};
  }
  std::string text;
  char buf[65536];
  while (in.read(buf, sizeof buf) || in.gcount() > 0) {
    text.append(buf, static_cast<size_t>(in.gcount()));
    if (text.size() > limit) break;  // the parser reports the size
  }
  ok = true;
  return text;
}

// The file a relative `use` names: in the using file's folder, else in the library path's
// folders in order; "" when none has it (`searched` then lists where it looked).
std::filesystem::path find_used(const std::filesystem::path& dir, const std::string& path, const LoadOptions& options,
                                std::string& searched) {
  std::error_code ec;
  if (std::filesystem::path(path).is_absolute())
    return std::filesystem::exists(path, ec) || options.open_files.count(canonical_path(path)) ? path : "";
  std::vector<std::filesystem::path> folders{dir};
  for (const auto& folder : options.library_path)
    if (!folder.empty()) folders.emplace_back(folder);
  for (const auto& folder : folders) {
    const std::filesystem::path candidate = folder / path;
    if (std::filesystem::exists(candidate, ec)) return candidate;
    if (!options.open_files.empty() && options.open_files.count(canonical_path(candidate.string())))
      return candidate;  // open in an editor, not saved yet
    searched += (searched.empty() ? "" : ", ") + (folder.empty() ? std::string(".") : folder.string());
  }
  return "";
}

// Parses a file and, recursively, the files it uses; programs are kept alive in `programs`.
void load_program(const std::shared_ptr<const SourceFile>& file, const LoadOptions& options,
                  std::vector<Diagnostic>& errors, std::deque<Program>& programs,
                  std::vector<std::string>& use_stack, std::set<std::string>& loaded, ContentHash& hash) {
  hash.add(file->text);
  programs.push_back(parse(file, errors, options.limits));
  const Program& p = programs.back();
  std::filesystem::path dir = std::filesystem::path(file->name).parent_path();
  for (const auto& u : p.uses) {
    std::string searched;
    std::filesystem::path target = find_used(dir, u.path, options, searched);
    if (target.empty()) {
      errors.push_back({u.location, "use \"" + u.path + "\": no such file in " + searched,
                        {"a relative use is looked for beside the file that uses it, then in TERMINUS_PATH's folders, "
                         "then in the installed library"}});
      continue;
    }
    const std::string canonical = canonical_path(target.string());
    if (std::find(use_stack.begin(), use_stack.end(), canonical) != use_stack.end()) {
      std::vector<std::string> chain;
      for (const auto& f : use_stack) chain.push_back("uses " + f);
      errors.push_back({u.location, "use \"" + u.path + "\" makes a cycle of files", chain});
      continue;
    }
    if (loaded.count(canonical)) continue;
    if (static_cast<int>(use_stack.size()) >= options.max_use_depth) {
      errors.push_back({u.location, "files nested by 'use' more than " + std::to_string(options.max_use_depth) + " deep", {}});
      continue;
    }
    bool ok = true;
    std::string why, text;
    if (auto open = options.open_files.find(canonical); open != options.open_files.end()) text = open->second;
    else text = read_file(target.string(), options.limits.max_file_bytes + 1, ok, why);
    if (!ok) {
      errors.push_back({u.location, "use \"" + u.path + "\": " + target.string() + " " + why, {}});
      continue;
    }
    loaded.insert(canonical);
    use_stack.push_back(canonical);
    load_program(std::make_shared<SourceFile>(SourceFile{target.lexically_normal().string(), std::move(text)}), options,
                 errors, programs, use_stack, loaded, hash);
    use_stack.pop_back();
  }
}

// Parses the file and those it uses into `programs`; false with `errors` where any did not parse.
bool parse_all(const std::shared_ptr<const SourceFile>& file, const LoadOptions& options, std::vector<Diagnostic>& errors,
               std::deque<Program>& programs, ContentHash& hash) {
  std::vector<std::string> use_stack{canonical_path(file->name)};
  std::set<std::string> loaded{use_stack[0]};
  load_program(file, options, errors, programs, use_stack, loaded, hash);
  return errors.empty();
}

LoadedDiagram load(const std::shared_ptr<const SourceFile>& file, const LoadOptions& options) {
  std::vector<Diagnostic> errors;
  std::deque<Program> programs;
  ContentHash hash;
  if (!parse_all(file, options, errors, programs, hash)) throw DiagramError(std::move(errors));
  detail::Lowerer lowerer(options, errors);
  for (const auto& p : programs) lowerer.add_subsystems(p);
  LoadedDiagram out = lowerer.lower(programs.front());
  if (!errors.empty()) throw DiagramError(std::move(errors));
  out.content_hash = hash.text();
  return out;
}

}  // namespace

std::string canonical_path(const std::string& path) {
  std::error_code ec;
  const std::string canonical = std::filesystem::weakly_canonical(path, ec).string();
  return ec ? std::filesystem::path(path).lexically_normal().string() : canonical;
}

std::vector<std::string> default_library_path() {
  std::vector<std::string> folders;
  if (const char* path = std::getenv("TERMINUS_PATH")) {
    std::string list = path;
    for (size_t begin = 0; begin <= list.size();) {
      const size_t end = std::min(list.find(':', begin), list.size());
      if (end > begin) folders.push_back(list.substr(begin, end - begin));
      begin = end + 1;
    }
  }
  std::error_code ec;
  const std::filesystem::path program = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const std::filesystem::path beside = (program.parent_path() / TERMINUS_LIBRARY_FROM_BIN).lexically_normal();
    if (std::filesystem::is_directory(beside, ec) && beside != TERMINUS_LIBRARY_DIR) folders.push_back(beside.string());
  }
  folders.push_back(TERMINUS_LIBRARY_DIR);
  return folders;
}

LoadedDiagram load_diagram_text(const std::string& name, std::string text, const LoadOptions& options) {
  return load(std::make_shared<SourceFile>(SourceFile{name, std::move(text)}), options);
}

DiagramAnalysis analyse_diagram_text(const std::string& name, std::string text, LoadOptions options) {
  DiagramAnalysis a;
  options.record_names = true;
  ContentHash hash;
  const bool parsed = parse_all(std::make_shared<SourceFile>(SourceFile{name, std::move(text)}), options, a.diagnostics, a.programs, hash);
  std::vector<Diagnostic> lowering;
  try {
    detail::Lowerer lowerer(options, lowering);
    for (const auto& p : a.programs) lowerer.add_subsystems(p);
    a.loaded = lowerer.lower(a.programs.front());
  } catch (const DiagramError& e) {
    lowering.insert(lowering.end(), e.diagnostics().begin(), e.diagnostics().end());
  }
  if (parsed) a.diagnostics = std::move(lowering);
  return a;
}

LoadedDiagram load_diagram_file(const std::string& path, const LoadOptions& options) {
  bool ok = false;
  std::string why;
  std::string text = read_file(path, options.limits.max_file_bytes + 1, ok, why);
  if (!ok) throw DiagramError(SourceLocation{}, path + " " + why);
  return load_diagram_text(path, std::move(text), options);
}

}  // namespace terminus::language
