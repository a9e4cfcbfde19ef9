#include "core/codegen/shipped_files.hpp"

#include <map>

namespace terminus {

namespace {
std::map<std::string, std::string>& files() {
  static std::map<std::string, std::string> table;
  return table;
}
}  // namespace

const std::string* shipped_file(const std::string& path) {
  const auto it = files().find(path);
  return it == files().end() ? nullptr : &it->second;
}

detail::ShippedFile::ShippedFile(const char* path, const char* text) { files()[path] = text; }

}  // namespace terminus
