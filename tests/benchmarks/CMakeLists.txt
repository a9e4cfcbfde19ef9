# Google Benchmark suite: `make benchmark` builds and runs it (see BENCHMARKS.md).
find_package(benchmark REQUIRED)
file(GLOB TERMINUS_BENCHMARK_SOURCES CONFIGURE_DEPENDS *.cpp)

# The figure-2 network and the PUMA560 planner as `terminus generate` writes them, generated at
# build time by the terminus of this build and timed beside the engine and hand-written loops.
set(TERMINUS_GENERATED_MODELS figure2:inverse_terminal puma560:puma560_rmp)
foreach(model ${TERMINUS_GENERATED_MODELS})
  string(REPLACE ":" ";" parts ${model})
  list(GET parts 0 name)
  list(GET parts 1 diagram)
  set(out ${CMAKE_CURRENT_BINARY_DIR}/generated/${name})
  add_custom_command(OUTPUT ${out}/${name}.cpp ${out}/${name}.hpp
    COMMAND terminus_cli generate ${PROJECT_SOURCE_DIR}/diagrams/${diagram}.tdl --out ${out} --name ${name}
    DEPENDS terminus_cli ${PROJECT_SOURCE_DIR}/diagrams/${diagram}.tdl ${PROJECT_SOURCE_DIR}/diagrams/lib/znn.tdl
    COMMENT "terminus generate ${diagram}.tdl")
  list(APPEND TERMINUS_BENCHMARK_SOURCES ${out}/${name}.cpp)
  list(APPEND TERMINUS_GENERATED_DIRS ${out})
endforeach()

add_executable(terminus_benchmarks ${TERMINUS_BENCHMARK_SOURCES})
target_link_libraries(terminus_benchmarks PRIVATE terminus terminus_lsp terminus_allocator benchmark::benchmark_main ${orocos_kdl_LIBRARIES})
target_include_directories(terminus_benchmarks PRIVATE ${PROJECT_SOURCE_DIR} ${TERMINUS_GENERATED_DIRS})
target_include_directories(terminus_benchmarks SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS})
target_compile_definitions(terminus_benchmarks PRIVATE TERMINUS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
