cmake_minimum_required(VERSION 3.25)
project(terminus VERSION 0.1.0 LANGUAGES CXX)

# The build: terminus_core (the engine), terminus_linear (the linear solvers),
# terminus_solvers (the integrators), terminus_blocks (the block library), the terminus
# command, tests, benchmarks and examples.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
include(GNUInstallDirs)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "-O2 -g -DNDEBUG")
# a*b + c is never fused into one rounding (on machines with FMA): the engine and the code
# `terminus generate` writes, built alike, give the same bits. Math functions do not set errno,
# which nothing reads: the same values, and sqrt is one instruction, sin and cos of one argument
# one sincos.
add_compile_options(-ffp-contract=off -fno-math-errno)

option(TERMINUS_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(TERMINUS_BUILD_TESTS "Build the tests" ON)
if(TERMINUS_SANITIZE OR TERMINUS_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(TERMINUS_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

# The Python module (python/): the engine's static libraries go into a shared object, so they
# are position-independent, without semantic interposition, so that the compiler inlines and
# calls directly as it does in an executable. The sanitizer and fuzzing builds leave it out.
if(TERMINUS_SANITIZE OR TERMINUS_FUZZ)
  set(TERMINUS_PYTHON_DEFAULT OFF)
else()
  set(TERMINUS_PYTHON_DEFAULT ON)
endif()
option(TERMINUS_PYTHON "Build the Python module (pybind11)" ${TERMINUS_PYTHON_DEFAULT})
if(TERMINUS_PYTHON)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  add_compile_options(-fno-semantic-interposition)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(orocos_kdl REQUIRED)
# Boost.Math's adaptive quadrature (headers only): settling times by quadrature of S.
find_package(Boost 1.74 REQUIRED)
find_path(MATIO_INCLUDE_DIR matio.h REQUIRED)
find_library(MATIO_LIBRARY matio REQUIRED)

# Debian 12's SuiteSparse 5 ships no CMake package: find its parts directly.
find_path(SUITESPARSE_INCLUDE_DIR klu.h PATH_SUFFIXES suitesparse REQUIRED)
foreach(part klu cholmod umfpack amd colamd btf suitesparseconfig)
  find_library(SUITESPARSE_${part}_LIBRARY ${part} REQUIRED)
  list(APPEND SUITESPARSE_LIBRARIES ${SUITESPARSE_${part}_LIBRARY})
endforeach()
add_library(terminus_suitesparse INTERFACE)
target_include_directories(terminus_suitesparse SYSTEM INTERFACE ${SUITESPARSE_INCLUDE_DIR})
target_link_libraries(terminus_suitesparse INTERFACE ${SUITESPARSE_LIBRARIES})

set(TERMINUS_WARNINGS -Wall -Wextra -Wpedantic -Wno-sign-compare -Wno-missing-field-initializers -Wno-restrict)

# ---- the engine ------------------------------------------------------------
file(GLOB TERMINUS_CORE_SOURCES CONFIGURE_DEPENDS
  core/*.cpp core/solvers/*.cpp core/output/*.cpp core/language/*.cpp core/codegen/*.cpp)
add_library(terminus_core STATIC ${TERMINUS_CORE_SOURCES})
target_include_directories(terminus_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/terminus>)
target_link_libraries(terminus_core PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json PRIVATE ${MATIO_LIBRARY})
target_include_directories(terminus_core SYSTEM PRIVATE ${MATIO_INCLUDE_DIR})
target_compile_options(terminus_core PRIVATE ${TERMINUS_WARNINGS})
# Where `use` finds the installed library of subsystems (diagrams/lib), after TERMINUS_PATH:
# beside the running program's bin/ (a relocated install), then where it was installed.
file(RELATIVE_PATH TERMINUS_LIBRARY_FROM_BIN ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_DATADIR}/terminus/lib)
target_compile_definitions(terminus_core PRIVATE TERMINUS_VERSION="${PROJECT_VERSION}"
                                                 TERMINUS_LIBRARY_DIR="${CMAKE_INSTALL_FULL_DATADIR}/terminus/lib"
                                                 TERMINUS_LIBRARY_FROM_BIN="${TERMINUS_LIBRARY_FROM_BIN}")

# ---- the linear solvers -------------------------------------------------------
# Dense LU, KLU and CHOLMOD behind one interface: a floor that the blocks (solve, inv, B / M)
# and the integrators (Newton matrices) both stand on.
file(GLOB TERMINUS_LINEAR_SOURCES CONFIGURE_DEPENDS linear/*.cpp)
add_library(terminus_linear STATIC ${TERMINUS_LINEAR_SOURCES})
target_link_libraries(terminus_linear PUBLIC terminus_core PRIVATE terminus_suitesparse)
target_compile_options(terminus_linear PRIVATE ${TERMINUS_WARNINGS})

# ---- the solvers -------------------------------------------------------------
# Each method registers itself from its file, as blocks do (so WHOLE_ARCHIVE too).
file(GLOB TERMINUS_SOLVER_SOURCES CONFIGURE_DEPENDS solvers/*.cpp)
add_library(terminus_solvers STATIC ${TERMINUS_SOLVER_SOURCES})
target_link_libraries(terminus_solvers PUBLIC terminus_core terminus_linear)
target_compile_options(terminus_solvers PRIVATE ${TERMINUS_WARNINGS})

# ---- the block library -------------------------------------------------------
# Blocks register themselves from static initialisers, so every object file is
# linked (WHOLE_ARCHIVE) even though nothing names a block directly.
file(GLOB TERMINUS_BLOCK_SOURCES CONFIGURE_DEPENDS blocks/*.cpp blocks/*/*.cpp)
# The kernels (kernels/), which the blocks and linear/ call and generated code includes: their text
# is embedded, for `terminus generate` to write beside the code.
file(GLOB TERMINUS_KERNELS CONFIGURE_DEPENDS RELATIVE ${PROJECT_SOURCE_DIR} kernels/*.hpp)
set(TERMINUS_SHIPPED ${PROJECT_BINARY_DIR}/generated/shipped_kernels.cpp)
list(TRANSFORM TERMINUS_KERNELS PREPEND ${PROJECT_SOURCE_DIR}/ OUTPUT_VARIABLE TERMINUS_KERNEL_PATHS)
string(REPLACE ";" "|" TERMINUS_KERNEL_LIST "${TERMINUS_KERNELS}")
add_custom_command(OUTPUT ${TERMINUS_SHIPPED}
  COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -DOUTPUT=${TERMINUS_SHIPPED} -DFILES=${TERMINUS_KERNEL_LIST} -P ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
  VERBATIM
  DEPENDS ${TERMINUS_KERNEL_PATHS} ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
  COMMENT "Embedding the kernels that generated code includes")
add_library(terminus_blocks STATIC ${TERMINUS_BLOCK_SOURCES} ${TERMINUS_SHIPPED})
target_link_libraries(terminus_blocks PUBLIC terminus_core terminus_linear PRIVATE ${orocos_kdl_LIBRARIES})
target_include_directories(terminus_blocks SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS} ${Boost_INCLUDE_DIRS})
target_compile_options(terminus_blocks PRIVATE ${TERMINUS_WARNINGS})

add_library(terminus INTERFACE)
add_library(terminus::terminus ALIAS terminus)
target_link_libraries(terminus INTERFACE "$<LINK_LIBRARY:WHOLE_ARCHIVE,terminus_blocks>"
                      "$<LINK_LIBRARY:WHOLE_ARCHIVE,terminus_solvers>" terminus_linear terminus_core)

# ---- the language server ------------------------------------------------------
# `terminus lsp` (docs/EDITORS.md): the compiler's facts, over the Language Server Protocol.
file(GLOB TERMINUS_LSP_SOURCES CONFIGURE_DEPENDS lsp/*.cpp)
add_library(terminus_lsp STATIC ${TERMINUS_LSP_SOURCES})
target_link_libraries(terminus_lsp PUBLIC terminus)
target_compile_options(terminus_lsp PRIVATE ${TERMINUS_WARNINGS})
target_compile_definitions(terminus_lsp PRIVATE TERMINUS_VERSION="${PROJECT_VERSION}")

# ---- the command -------------------------------------------------------------
file(GLOB TERMINUS_CLI_SOURCES CONFIGURE_DEPENDS core/cli/*.cpp)
add_executable(terminus_cli ${TERMINUS_CLI_SOURCES})
set_target_properties(terminus_cli PROPERTIES OUTPUT_NAME terminus)
target_link_libraries(terminus_cli PRIVATE terminus terminus_lsp CLI11::CLI11)
target_compile_options(terminus_cli PRIVATE ${TERMINUS_WARNINGS})
# Sweeps over MPI's ranks (mpirun -n N terminus sweep ...): OpenMPI where it is installed; without
# it terminus builds, and says so to a sweep that mpirun starts.
set(MPI_CXX_SKIP_MPICXX ON)  # the C API only, not the deprecated C++ bindings
find_package(MPI COMPONENTS CXX)
if(MPI_CXX_FOUND)
  target_link_libraries(terminus_cli PRIVATE MPI::MPI_CXX)
  target_compile_definitions(terminus_cli PRIVATE TERMINUS_HAVE_MPI=1)
endif()

# The front end and the compiler build a diagram of up to 10^6 small blocks at once, and
# glibc's malloc was half of `terminus check`'s time on a chain of 10^5 definitions;
# jemalloc makes it 1.6x faster (BENCHMARKS.md). The executables link it; the library
# leaves the allocator to its user. Not with the sanitizers, which bring their own.
add_library(terminus_allocator INTERFACE)
if(NOT (TERMINUS_SANITIZE OR TERMINUS_FUZZ))
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(JEMALLOC REQUIRED IMPORTED_TARGET jemalloc)
  target_link_libraries(terminus_allocator INTERFACE PkgConfig::JEMALLOC)
endif()
target_link_libraries(terminus_cli PRIVATE terminus_allocator)

# ---- examples ----------------------------------------------------------------
add_executable(harmonic_oscillator examples/harmonic_oscillator.cpp)
target_link_libraries(harmonic_oscillator PRIVATE terminus)
foreach(part reproduce_part1 reproduce_part2 work_precision)
  add_executable(${part} examples/${part}.cpp)
  target_link_libraries(${part} PRIVATE terminus)
  target_include_directories(${part} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
endforeach()

if(TERMINUS_PYTHON)
  add_subdirectory(python)
endif()

if(TERMINUS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# ---- fuzzing (clang only): cmake -DCMAKE_CXX_COMPILER=clang++ -DTERMINUS_FUZZ=ON -------
option(TERMINUS_FUZZ "Build the libFuzzer target (needs clang)" OFF)
if(TERMINUS_FUZZ)
  add_executable(diagram_fuzz tests/fuzz/diagram_fuzz.cpp)
  target_link_libraries(diagram_fuzz PRIVATE terminus terminus_lsp)
  target_compile_options(diagram_fuzz PRIVATE -fsanitize=fuzzer)
  target_link_options(diagram_fuzz PRIVATE -fsanitize=fuzzer)
endif()

# ---- the CMake package: cmake --install, then find_package(terminus) -----------------
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS terminus_core terminus_linear terminus_solvers terminus_blocks terminus terminus_suitesparse EXPORT terminusTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS terminus_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY diagrams/lib/ DESTINATION ${CMAKE_INSTALL_DATADIR}/terminus/lib FILES_MATCHING PATTERN "*.tdl")
install(DIRECTORY core/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/terminus/core FILES_MATCHING PATTERN "*.hpp")
install(DIRECTORY blocks/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/terminus/blocks FILES_MATCHING PATTERN "*.hpp")
install(DIRECTORY kernels/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/terminus/kernels FILES_MATCHING PATTERN "*.hpp")
install(DIRECTORY solvers/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/terminus/solvers FILES_MATCHING PATTERN "*.hpp")
install(DIRECTORY linear/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/terminus/linear FILES_MATCHING PATTERN "*.hpp")
install(EXPORT terminusTargets NAMESPACE terminus:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/terminus)
configure_package_config_file(cmake/terminusConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/terminusConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/terminus)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/terminusConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/terminusConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/terminusConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/terminus)
