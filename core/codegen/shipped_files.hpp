// Files that generated code includes and the generator copies beside it (the kernels of
// kernels/): their text, embedded in the program at build time (cmake/embed_files.cmake).
#pragma once

#include <string>

namespace terminus {

// The text of a shipped file by its path in the source tree ("kernels/norms.hpp"), or
// nullptr when none has that path.
const std::string* shipped_file(const std::string& path);

namespace detail {
struct ShippedFile {
  ShippedFile(const char* path, const char* text);
};
}  // namespace detail

}  // namespace terminus
