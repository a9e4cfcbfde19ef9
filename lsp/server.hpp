// `terminus lsp`: a Language Server Protocol server for diagram files (docs/EDITORS.md).
#pragma once

#include <iosfwd>

namespace terminus::lsp {

// Answers the client's messages on `in` on `out` until `exit`; the exit code: 0 after a
// `shutdown` request, 1 otherwise (LSP 3.17, "exit").
int serve(std::istream& in, std::ostream& out);

}  // namespace terminus::lsp
