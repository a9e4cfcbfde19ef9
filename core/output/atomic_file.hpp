// Output files appear completely or not at all: written beside the target, then renamed.
#pragma once

#include <functional>
#include <ostream>
#include <string>

namespace terminus {

// Calls write on a stream to a temporary file in the target's directory, syncs it,
// and renames it over path. Throws std::runtime_error (naming the path) on any
// failure, leaving no temporary file and the old file, if any, untouched.
void write_file_atomically(const std::string& path, const std::function<void(std::ostream&)>& write);

}  // namespace terminus
