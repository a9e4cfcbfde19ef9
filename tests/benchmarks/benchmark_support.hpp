// Shared by the benchmarks: where the sources are, and a refusal to time a debug build.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <string>

namespace terminus {

inline std::string source_directory() { return TERMINUS_SOURCE_DIR; }

// Benchmarks of an unoptimised build measure nothing useful: refuse unless forced.
struct ReleaseBuildCheck {
  ReleaseBuildCheck() {
#ifndef NDEBUG
    if (!std::getenv("TERMINUS_BENCHMARK_DEBUG")) {
      std::fprintf(stderr, "error: this is a debug build (assertions on); benchmark a Release build (cmake -DCMAKE_BUILD_TYPE=Release), "
                           "or set TERMINUS_BENCHMARK_DEBUG=1 to run anyway\n");
      std::exit(2);
    }
    std::fprintf(stderr, "warning: DEBUG BUILD - these numbers mean nothing\n");
#endif
  }
};
inline const ReleaseBuildCheck release_build_check;

}  // namespace terminus
