// `terminus fmt`: diagram files (and the ```tdl blocks of Markdown files) in the canonical layout.
#pragma once

#include <string>
#include <vector>

namespace terminus {

// Formats each file, and each .tdl and .md file under each folder, in place; with `check`,
// writes nothing and names the files that are not formatted. Returns the exit code: 0, or 1
// when `check` found a file to format; a file that does not parse throws DiagramError (2).
int format_files(const std::vector<std::string>& paths, bool check);

}  // namespace terminus
