// The language front end: a diagram file (and the files it uses) to a Diagram, with
// the run settings and parameters it declares.
#pragma once

#include "core/diagram.hpp"
#include "core/language/parser.hpp"
#include "core/settings.hpp"

#include <map>
#include "core/limits.hpp"

#include <deque>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace terminus::language {

// TERMINUS_PATH's folders, then the installed library's folder: share/terminus/lib beside the
// running program's bin/ where there is one (an install moved elsewhere), then the install's.
std::vector<std::string> default_library_path();

struct LoadOptions {
  // --set NAME=VALUE: VALUE is an expression, evaluated like the param's own value.
  std::vector<std::pair<std::string, std::string>> overrides;
  ParseLimits limits;
  size_t max_blocks = limits::blocks;
  double max_matrix_elements = limits::signal_elements;  // eye, zeros, ones and ranges
  int max_subsystem_depth = 64;
  int max_use_depth = 32;
  // Where `use "FILE"` looks after the using file's folder, in order: by default the folders
  // of TERMINUS_PATH (separated by ':'), then the installed library (share/terminus/lib).
  std::vector<std::string> library_path = default_library_path();
  // Texts to read instead of the files, by canonical_path(): an editor's unsaved buffers, which
  // a file being edited may `use`.
  std::map<std::string, std::string> open_files;
  // Keep LoadedDiagram::names (the language server's hover; off for runs of 10^5 definitions).
  bool record_names = false;
};

// How the loader names a file (for `use` cycles, files used twice, LoadOptions::open_files): its
// path with symbolic links and . and .. resolved, as far as it exists; lexically normal if not.
std::string canonical_path(const std::string& path);

// A name a definition or a subsystem's input gives a signal, in one scope: the file's top level
// (instance "") or one subsystem instance ("X/", "X/inner/").
struct DefinedName {
  std::string name;
  SourceLocation where;  // of the name in the definition (or in the subsystem's header)
  std::string instance;
  SignalRef signal;
};


struct LoadedDiagram {
  Diagram diagram;
  SimulationSettings settings;          // defaults, updated by the file's simulate statement
  std::set<std::string> settings_given;  // names the file's simulate statement set
  std::map<std::string, ParamValue> params;  // the file's top-level params, after overrides
  std::string content_hash;  // of the file's text and every file it uses (core/provenance.hpp)
  std::vector<DefinedName> names;  // with LoadOptions::record_names
};

// What an editor is told about a file as it is being written: every problem found (nothing is
// thrown for the diagram's mistakes), the programs parsed (the file's first, then those it uses,
// as far as they parse) and, where the file was lowered, the diagram so far. A file with syntax
// errors is lowered all the same (what parsed of it), for its names' shapes, but only its syntax
// errors are reported, as `terminus check` would.
struct DiagramAnalysis {
  std::vector<Diagnostic> diagnostics;
  std::deque<Program> programs;
  std::optional<LoadedDiagram> loaded;
};
DiagramAnalysis analyse_diagram_text(const std::string& name, std::string text, LoadOptions options);

// Throws DiagramError with every independent problem found, located in the files.
LoadedDiagram load_diagram_file(const std::string& path, const LoadOptions& options = {});
LoadedDiagram load_diagram_text(const std::string& name, std::string text, const LoadOptions& options = {});

}  // namespace terminus::language
