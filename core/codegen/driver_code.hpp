// The text around the generated model's code (core/codegen/generate.hpp): its header, the start
// of its source, the driver that runs it and writes a run's CSV, and the CMakeLists.txt that
// builds both. "@MODEL@" in a text is the model's name.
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
};

std::string replace_name(std::string text, const std::string& name);
std::string model_header(const ModelText& m);
std::string model_source_start(const ModelText& m);  // through the opening of the anonymous namespace
// header: the CSV's first line; logged: the model's members, in the order of its columns.
std::string driver_source(const ModelText& m, const std::string& header, const std::vector<std::string>& logged, const SimulationSettings& settings);
std::string cmake_lists(const std::string& name, const std::vector<ModelWriter::Library>& libraries);

}  // namespace terminus
