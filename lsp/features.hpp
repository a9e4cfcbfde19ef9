// What the server answers about a place in a document: hover, completion, signature help and
// the outline. Every fact comes from the compiler (the document's analysis) or from the
// registries (blocks, built-ins, settings, solvers); none is written here.
#pragma once

#include "lsp/document.hpp"

#include <nlohmann/json.hpp>

namespace terminus::lsp {

// Markdown for the name at a 1-based line and byte column; null where there is nothing to say.
nlohmann::json hover(const Document& d, int line, int column);
nlohmann::json completion(const Document& d, int line, int column);
nlohmann::json signature_help(const Document& d, int line, int column);
nlohmann::json document_symbols(const Document& d);

// A block's documentation as Markdown (its ports, parameters with defaults, derivative rule).
std::string block_markdown(const std::string& type);

}  // namespace terminus::lsp
