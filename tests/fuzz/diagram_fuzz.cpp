// libFuzzer target: any bytes, as a diagram file, are parsed, lowered and compiled;
// whatever is wrong must come back as a DiagramError, never a crash, a hang or a
// sanitizer report. A compiled diagram is also evaluated once.
#include "core/compiled_diagram.hpp"
#include "core/error.hpp"
#include "core/language/front_end.hpp"

#include <cstddef>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace terminus;
  language::LoadOptions options;
  options.max_blocks = 5000;             // keep each input fast: limits are tested, not hit hard
  options.max_matrix_elements = 100000;
  options.limits.max_file_bytes = 1 << 16;
  try {
    auto loaded = language::load_diagram_text("fuzz.tdl", std::string(reinterpret_cast<const char*>(data), size), options);
    auto compiled = compile(std::move(loaded.diagram));
    Vector x, xdot(compiled->state_size());
    compiled->initial_state(x);
    try {
      compiled->evaluate(0.5, x.data(), xdot.data());
    } catch (const SimulationError&) {
    }
  } catch (const DiagramError&) {
  }
  return 0;
}
