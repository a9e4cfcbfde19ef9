// Where a block or a connection came from in a diagram file (1-based line and column).
#pragma once

#include <memory>
#include <string>
#include <string_view>

namespace terminus {

// A diagram file's name and text, shared by every location in it, so that an
// error can show the offending line.
struct SourceFile {
  std::string name;
  std::string text;
  std::string_view line(int line_number) const;  // without the newline; "" if out of range
};

struct SourceLocation {
  std::shared_ptr<const SourceFile> file;
  int line = 0;
  int column = 0;
  int length = 1;  // how many characters the caret line underlines

  bool known() const { return file && line > 0; }
  // "file:line:col", or "" when unknown
  std::string str() const;
  // "file:line", as runtime errors cite a block
  std::string file_line() const;
};

}  // namespace terminus
