// Places and URIs (protocol.hpp).
#include "lsp/protocol.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>

namespace terminus::lsp {

namespace {
bool continuation_byte(unsigned char c) { return (c & 0xC0) == 0x80; }
int units_of(unsigned char lead) { return lead >= 0xF0 ? 2 : 1; }  // outside the BMP: a surrogate pair

std::string_view line_of(const std::string& text, int line) {  // 1-based
  size_t begin = 0;
  for (int l = 1; l < line; ++l) {
    const size_t eol = text.find('\n', begin);
    if (eol == std::string::npos) return {};
    begin = eol + 1;
  }
  const size_t end = std::min(text.find('\n', begin), text.size());
  return std::string_view(text).substr(begin, end - begin);
}
}  // namespace

int utf16_units(std::string_view line, int bytes) {
  int units = 0;
  for (int i = 0; i < bytes && i < static_cast<int>(line.size()); ++i)
    if (!continuation_byte(static_cast<unsigned char>(line[i]))) units += units_of(static_cast<unsigned char>(line[i]));
  return units + std::max(0, bytes - static_cast<int>(line.size()));
}

int byte_count(std::string_view line, int units) {
  int i = 0;
  while (units > 0 && i < static_cast<int>(line.size())) {
    units -= units_of(static_cast<unsigned char>(line[i]));
    ++i;
    while (i < static_cast<int>(line.size()) && continuation_byte(static_cast<unsigned char>(line[i]))) ++i;
  }
  return i + std::max(0, units);
}

nlohmann::json range(const SourceLocation& where) {
  if (!where.known()) return {{"start", {{"line", 0}, {"character", 0}}}, {"end", {{"line", 0}, {"character", 0}}}};
  const std::string_view line = where.file->line(where.line);
  const int begin = where.column - 1;
  const int end = begin + std::max(1, where.length);
  return {{"start", {{"line", where.line - 1}, {"character", utf16_units(line, begin)}}},
          {"end", {{"line", where.line - 1}, {"character", utf16_units(line, end)}}}};
}

std::pair<int, int> place(const std::string& text, const nlohmann::json& position) {
  const int line = position.at("line").get<int>() + 1;
  return {line, byte_count(line_of(text, line), position.at("character").get<int>()) + 1};
}

std::string path_of(const std::string& uri) {
  std::string p = uri.rfind("file://", 0) == 0 ? uri.substr(7) : uri;
  std::string out;
  for (size_t i = 0; i < p.size(); ++i) {
    if (p[i] == '%' && i + 2 < p.size() && std::isxdigit(static_cast<unsigned char>(p[i + 1])) && std::isxdigit(static_cast<unsigned char>(p[i + 2]))) {
      out += static_cast<char>(std::stoi(p.substr(i + 1, 2), nullptr, 16));
      i += 2;
    } else {
      out += p[i];
    }
  }
  return out;
}

std::string uri_of(const std::string& path) {
  std::error_code ec;
  std::string absolute = std::filesystem::absolute(path, ec).lexically_normal().string();
  if (ec) absolute = path;
  std::string out = "file://";
  for (unsigned char c : absolute) {
    if (std::isalnum(c) || std::string_view("/-._~").find(static_cast<char>(c)) != std::string_view::npos) {
      out += static_cast<char>(c);
    } else {
      char buf[4];
      std::snprintf(buf, sizeof buf, "%%%02X", c);
      out += buf;
    }
  }
  return out;
}

}  // namespace terminus::lsp
