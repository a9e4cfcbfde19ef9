// The protocol's places: LSP counts lines from 0 and characters in UTF-16 code units; the
// compiler counts both from 1 and columns in bytes. And file paths as file:// URIs.
#pragma once

#include "core/source_location.hpp"

#include <nlohmann/json.hpp>

#include <string>
#include <string_view>

namespace terminus::lsp {

// UTF-16 units in the first `bytes` bytes of a line, and back.
int utf16_units(std::string_view line, int bytes);
int byte_count(std::string_view line, int units);

// {"start": {...}, "end": {...}} of a located range (length bytes from its column).
nlohmann::json range(const SourceLocation& where);
// A 1-based line and byte column from an LSP position in a text.
std::pair<int, int> place(const std::string& text, const nlohmann::json& position);

std::string path_of(const std::string& uri);  // file:///a%20b/c.tdl -> /a b/c.tdl
std::string uri_of(const std::string& path);  // an absolute path (a relative one is made so)

}  // namespace terminus::lsp
