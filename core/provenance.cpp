#include "core/provenance.hpp"

#include <cstdio>

namespace terminus {

std::string terminus_version() { return TERMINUS_VERSION; }

void ContentHash::add(std::string_view text) {
  // the length first, so that the files' boundaries are part of what is hashed
  const std::string length = std::to_string(text.size()) + ":";
  for (std::string_view part : {std::string_view(length), text})
    for (unsigned char c : part) {
      hash_ ^= c;
      hash_ *= 1099511628211ull;
    }
}

std::string ContentHash::text() const {
  char digits[17];
  std::snprintf(digits, sizeof digits, "%016llx", static_cast<unsigned long long>(hash_));
  return std::string("fnv1a64:") + digits;
}

}  // namespace terminus
