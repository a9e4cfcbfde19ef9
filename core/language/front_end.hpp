// The language front end: a diagram file (and the files it uses) to a Diagram, with
// the run settings and parameters it declares.
#pragma once

#include "core/diagram.hpp"
#include "core/language/parser.hpp"
#include "core/settings.hpp"

#include <map>
#include "core/limits.hpp"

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
};


struct LoadedDiagram {
  Diagram diagram;
  SimulationSettings settings;          // defaults, updated by the file's simulate statement
  std::set<std::string> settings_given;  // names the file's simulate statement set
  std::map<std::string, ParamValue> params;  // the file's top-level params, after overrides
  std::string content_hash;  // of the file's text and every file it uses (core/provenance.hpp)
};

// Throws DiagramError with every independent problem found, located in the files.
LoadedDiagram load_diagram_file(const std::string& path, const LoadOptions& options = {});
LoadedDiagram load_diagram_text(const std::string& name, std::string text, const LoadOptions& options = {});

}  // namespace terminus::language
