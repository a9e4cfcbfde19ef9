// What a run's outputs record of how they were made, so that a figure can be traced to the
// run that drew it: terminus's version, a hash of the diagram's text (with every file it
// uses), and every top-level parameter's value after the command line's overrides.
#pragma once

#include "core/params.hpp"

#include <cstdint>
#include <map>
#include <string>
#include <string_view>

namespace terminus {

struct Provenance {
  std::string diagram_hash;                      // content_hash() of the files read
  std::map<std::string, ParamValue> parameters;  // by name
};

// terminus's version, as CMake's project() gives it.
std::string terminus_version();

// FNV-1a, 64 bits (Fowler, Noll and Vo): a stable hash of content, not a cryptographic one.
// Feed each file's text in the order read; `text` then "fnv1a64:" and 16 hex digits.
class ContentHash {
 public:
  void add(std::string_view text);
  std::string text() const;

 private:
  std::uint64_t hash_ = 14695981039346656037ull;
};

}  // namespace terminus
