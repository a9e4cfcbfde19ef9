// LSP framing (json_rpc.hpp); the base protocol, LSP 3.17 "Header Part".
#include "lsp/json_rpc.hpp"

#include <istream>
#include <ostream>
#include <string>

namespace terminus::lsp {

namespace {
constexpr size_t max_message_bytes = 64 << 20;  // a 4 MiB diagram, escaped, with room
}

std::optional<nlohmann::json> read_message(std::istream& in) {
  std::string line;
  long long length = -1;
  bool any = false;
  while (std::getline(in, line)) {
    any = true;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) break;
    const std::string key = "Content-Length:";
    if (line.compare(0, key.size(), key) == 0) {
      try {
        length = std::stoll(line.substr(key.size()));
      } catch (const std::exception&) {
        throw FramingError("bad Content-Length header: " + line);
      }
    }
  }
  if (!any) return std::nullopt;
  if (!in && line.empty()) return std::nullopt;
  if (length < 0) throw FramingError("a message without a Content-Length header");
  if (static_cast<unsigned long long>(length) > max_message_bytes) throw FramingError("a message of " + std::to_string(length) + " bytes");
  std::string body(static_cast<size_t>(length), '\0');
  in.read(body.data(), length);
  if (in.gcount() != length) return std::nullopt;  // the client went away mid-message
  try {
    return nlohmann::json::parse(body);
  } catch (const nlohmann::json::parse_error& e) {
    throw FramingError(std::string("a message that is not JSON: ") + e.what());
  }
}

void write_message(std::ostream& out, const nlohmann::json& message) {
  // Invalid UTF-8 in a diagram's text (a message quoting it) is replaced, not thrown.
  const std::string body = message.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  out << "Content-Length: " << body.size() << "\r\n\r\n" << body;
  out.flush();
}

}  // namespace terminus::lsp
