# Google Benchmark suite: `make benchmark` builds and runs it (see BENCHMARKS.md).
find_package(benchmark REQUIRED)
file(GLOB TERMINUS_BENCHMARK_SOURCES CONFIGURE_DEPENDS *.cpp)
add_executable(terminus_benchmarks ${TERMINUS_BENCHMARK_SOURCES})
target_link_libraries(terminus_benchmarks PRIVATE terminus terminus_lsp terminus_allocator benchmark::benchmark_main)
target_include_directories(terminus_benchmarks PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(terminus_benchmarks PRIVATE TERMINUS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
