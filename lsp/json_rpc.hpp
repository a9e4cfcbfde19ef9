// JSON-RPC 2.0 messages framed as the Language Server Protocol frames them: a header
// "Content-Length: N" (and optional others), a blank line, then N bytes of JSON.
#pragma once

#include <nlohmann/json.hpp>

#include <iosfwd>
#include <optional>
#include <stdexcept>

namespace terminus::lsp {

// A frame that is not one (no Content-Length, a body that is not JSON): the server answers
// with a parse error and reads on.
struct FramingError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The next message; nullopt at the end of the input. Throws FramingError for a broken frame.
std::optional<nlohmann::json> read_message(std::istream& in);
void write_message(std::ostream& out, const nlohmann::json& message);

}  // namespace terminus::lsp
