// The generated model's files around its nodes' code (core/codegen/generate.hpp): its header,
// its source, the driver that runs it and writes a run's CSV, and the CMakeLists.txt that builds
// both. "@MODEL@" in a text is the model's name.
#pragma once

#include "core/codegen/model_writer.hpp"
#include "core/settings.hpp"

#include <string>
#include <vector>

namespace terminus {

struct ModelText {
  std::string name, source;
  std::string includes;        // #include lines
  std::string params;          // members of NAME_params
  std::string logged;          // the logged signals, members of NAME_model
  std::string buffers, members;
  Index state_buffer_size;     // at least 1
  int stages;
  double step, start;
  Index state_size;
  // The code: the folded constants; x(0) into the parameters, and from them into the state;
  // the RK step; dx/dt's nodes on t alone, its locals and its other nodes (with the states'
  // derivatives); the search for the first signal that holds NaN or Inf; the outputs' nodes
  // and the copies into the logged members.
  std::string constants, default_params, initial_state, step_code;
  std::string time_only, locals, derivatives, non_finite, outputs;
};

std::string replace_name(std::string text, const std::string& name);
std::string model_header(const ModelText& m);
std::string model_source(const ModelText& m);
// header: the CSV's first line; logged: the model's members, in the order of its columns.
std::string driver_source(const ModelText& m, const std::string& header, const std::vector<std::string>& logged, const SimulationSettings& settings);
std::string cmake_lists(const std::string& name, const std::vector<ModelWriter::Library>& libraries);

}  // namespace terminus
