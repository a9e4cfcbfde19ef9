// `terminus fmt` (format_files.hpp).
#include "core/cli/format_files.hpp"
#include "core/error.hpp"
#include "core/language/format.hpp"
#include "core/output/atomic_file.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace terminus {

namespace {

bool formattable(const std::filesystem::path& p) { return p.extension() == ".tdl" || p.extension() == ".md"; }

std::vector<std::string> files_in(const std::vector<std::string>& paths) {
  std::vector<std::string> files;
  for (const auto& path : paths) {
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec)) {
      std::vector<std::string> found;
      for (const auto& entry : std::filesystem::recursive_directory_iterator(path, ec))
        if (entry.is_regular_file() && formattable(entry.path())) found.push_back(entry.path().string());
      std::sort(found.begin(), found.end());
      files.insert(files.end(), found.begin(), found.end());
    } else if (std::filesystem::exists(path, ec)) {
      files.push_back(path);
    } else {
      throw UsageError(path + ": no such file or folder");
    }
  }
  return files;
}

}  // namespace

int format_files(const std::vector<std::string>& paths, bool check) {
  std::vector<Diagnostic> errors;
  std::vector<std::string> unformatted;
  for (const auto& file : files_in(paths)) {
    std::ifstream in(file, std::ios::binary);
    if (!in) throw UsageError(file + ": cannot be opened");
    std::stringstream text;
    text << in.rdbuf();
    const std::string original = text.str();
    const auto formatted = std::filesystem::path(file).extension() == ".md"
                               ? language::format_markdown(file, original, errors)
                               : language::format_diagram(file, original, errors);
    if (!formatted || *formatted == original) continue;
    unformatted.push_back(file);
    if (!check) write_file_atomically(file, [&](std::ostream& out) { out << *formatted; });
  }
  if (!errors.empty()) throw DiagramError(std::move(errors));
  for (const auto& file : unformatted) std::printf("%s%s\n", check ? "not formatted: " : "formatted ", file.c_str());
  return check && !unformatted.empty() ? 1 : 0;
}

}  // namespace terminus
