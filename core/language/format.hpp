// The canonical layout of a diagram file (`terminus fmt`; the language server's formatting).
#pragma once

#include "core/error.hpp"

#include <optional>
#include <string>
#include <vector>

namespace terminus::language {

// The file's text in the one layout (docs/LANGUAGE.md, "Layout"): one space around =, +, -, \,
// comparisons and ->, none around *, /, ^, : and inside brackets, one after , and ;; the
// = of consecutive definitions (and of consecutive params) aligned; trailing comments of
// consecutive lines aligned; a subsystem's body indented by two; a line broken inside ( or [
// (or after ...) continued under the first character after the innermost open bracket; at most
// one blank line in a row. Every comment and line break is kept; inside [ ], where a space
// separates elements, a space is kept where there was one.
// A file that does not parse is not formatted: nullopt, with the parser's errors in `errors`.
std::optional<std::string> format_diagram(const std::string& name, const std::string& text, std::vector<Diagnostic>& errors);

// An expression's text on one line, spaced as format_diagram spaces it: the name `log` gives
// what it logs without `as`, and the label of a block the user did not name, so that neither
// depends on the layout. A row break inside [ ] becomes ';', comments are left out.
std::string canonical_expression(const std::string& text);

// A Markdown file with every ```tdl block formatted; errors are located in the Markdown file.
std::optional<std::string> format_markdown(const std::string& name, const std::string& text, std::vector<Diagnostic>& errors);

}  // namespace terminus::language
