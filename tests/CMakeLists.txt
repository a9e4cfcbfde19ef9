find_package(GTest REQUIRED)
include(GoogleTest)

# No test takes more than about a minute and a half, even under the sanitizers: one that takes
# ten is hung, and is ended and named as failed rather than holding up the whole run.
set(TERMINUS_TEST_TIMEOUT 600)

# Unit tests of the engine's parts and of the block families, and whole-diagram tests.
file(GLOB TERMINUS_TEST_SOURCES CONFIGURE_DEPENDS core/*_test.cpp blocks/*_test.cpp diagrams/*_test.cpp linear/*_test.cpp lsp/*_test.cpp)
list(FILTER TERMINUS_TEST_SOURCES EXCLUDE REGEX "allocation_test.cpp$")
add_executable(terminus_tests ${TERMINUS_TEST_SOURCES})
target_link_libraries(terminus_tests PRIVATE terminus terminus_lsp GTest::gtest_main)
target_include_directories(terminus_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(terminus_tests PRIVATE GTest::gmock)
target_compile_definitions(terminus_tests PRIVATE
  TERMINUS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  TERMINUS_CLI="$<TARGET_FILE:terminus_cli>")
add_dependencies(terminus_tests terminus_cli)
gtest_discover_tests(terminus_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT ${TERMINUS_TEST_TIMEOUT})

# Counts heap allocations by replacing operator new, so it is a program of its own.
add_executable(allocation_test core/allocation_test.cpp)
target_link_libraries(allocation_test PRIVATE terminus GTest::gtest_main)
target_compile_definitions(allocation_test PRIVATE TERMINUS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(allocation_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT ${TERMINUS_TEST_TIMEOUT})

# The C++ example checks itself against the exact solution.
add_test(NAME example.harmonic_oscillator COMMAND harmonic_oscillator)
set_tests_properties(example.harmonic_oscillator PROPERTIES TIMEOUT ${TERMINUS_TEST_TIMEOUT})

# cmake --install, then a program outside the tree built with find_package(terminus).
set(TERMINUS_PACKAGE_TEST_FLAGS "")
if(TERMINUS_SANITIZE)
  set(TERMINUS_PACKAGE_TEST_FLAGS "-fsanitize=address,undefined")
endif()
set(TERMINUS_PACKAGE_TEST_PYTHON "")
if(TERMINUS_PYTHON)
  set(TERMINUS_PACKAGE_TEST_PYTHON ${Python3_EXECUTABLE})
endif()
add_test(NAME package.find_package
         COMMAND ${PROJECT_SOURCE_DIR}/tests/package_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR} "${TERMINUS_PACKAGE_TEST_FLAGS}"
                 "${TERMINUS_PACKAGE_TEST_PYTHON}")
set_tests_properties(package.find_package PROPERTIES TIMEOUT ${TERMINUS_TEST_TIMEOUT})

# terminus generate: every shipped diagram with a fixed-step solver, generated, built and run, gives
# the engine's CSV byte for byte and allocates nothing in 10^4 steps after initialize; and so
# does one network with each of the other fixed-step methods (the step code from their tableaux).
file(GLOB TERMINUS_SHIPPED_DIAGRAMS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/diagrams/*.tdl)
foreach(diagram ${TERMINUS_SHIPPED_DIAGRAMS})
  file(STRINGS ${diagram} fixed_step REGEX "solver = ode[1-58]([ ,]|$)")
  if(NOT fixed_step)
    continue()
  endif()
  get_filename_component(name ${diagram} NAME_WE)
  add_test(NAME generate.${name}
           COMMAND sh ${PROJECT_SOURCE_DIR}/tests/codegen/generated_model_test.sh $<TARGET_FILE:terminus_cli> ${PROJECT_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/generated/${name} ${diagram} --log-step 1e-3)
  list(APPEND TERMINUS_GENERATE_TESTS generate.${name})
endforeach()
# Every other block with generated code, in one network (a filter, a ramp, each activation law
# and element-wise function, products, right divisions and solves with their derivatives).
add_test(NAME generate.every_emitter
         COMMAND sh ${PROJECT_SOURCE_DIR}/tests/codegen/generated_model_test.sh $<TARGET_FILE:terminus_cli> ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/generated/every_emitter ${PROJECT_SOURCE_DIR}/tests/codegen/data/every_emitter.tdl --log-step 1e-3)
list(APPEND TERMINUS_GENERATE_TESTS generate.every_emitter)
foreach(solver ode1 ode2 ode3 ode5 ode8)
  add_test(NAME generate.right_inverse_terminal.${solver}
           COMMAND sh ${PROJECT_SOURCE_DIR}/tests/codegen/generated_model_test.sh $<TARGET_FILE:terminus_cli> ${PROJECT_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/generated/right_inverse_terminal_${solver} ${PROJECT_SOURCE_DIR}/diagrams/right_inverse_terminal.tdl
                   --solver ${solver} --step 1e-3 --stop 2 --log-step 0)
  list(APPEND TERMINUS_GENERATE_TESTS generate.right_inverse_terminal.${solver})
endforeach()
# README's example: a controller's loop around the generated PUMA560 planner.
add_test(NAME example.generated_controller
         COMMAND sh ${PROJECT_SOURCE_DIR}/tests/codegen/controller_example_test.sh $<TARGET_FILE:terminus_cli> ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/generated/controller)
list(APPEND TERMINUS_GENERATE_TESTS example.generated_controller)
set_tests_properties(${TERMINUS_GENERATE_TESTS} PROPERTIES TIMEOUT ${TERMINUS_TEST_TIMEOUT})

# Authoring: every shipped diagram (and the reference's examples) is in the canonical layout,
# and neovim's LSP client and Emacs's eglot (Debian's, headless), each set up as docs/EDITORS.md
# says, read a diagnostic and a shape from the server.
add_test(NAME fmt.check COMMAND terminus_cli fmt --check diagrams docs examples README.md WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
foreach(client neovim emacs)
  add_test(NAME lsp.${client} COMMAND sh ${PROJECT_SOURCE_DIR}/tests/lsp/editor_clients_test.sh $<TARGET_FILE:terminus_cli> ${PROJECT_SOURCE_DIR} ${client})
endforeach()
# The TextMate grammar highlights every shipped diagram (a small TextMate tokenizer in Python).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME editors.grammar COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/editors/grammar_test.py ${PROJECT_SOURCE_DIR})
set_tests_properties(fmt.check lsp.neovim lsp.emacs editors.grammar PROPERTIES TIMEOUT ${TERMINUS_TEST_TIMEOUT})

# The Python module's tests (pytest, Debian's python3-pytest): the module from the build tree.
if(TERMINUS_PYTHON)
  add_test(NAME python.pytest COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/tests/python)
  set_tests_properties(python.pytest PROPERTIES TIMEOUT ${TERMINUS_TEST_TIMEOUT}
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;TERMINUS_CLI=$<TARGET_FILE:terminus_cli>;TERMINUS_SOURCE_DIR=${PROJECT_SOURCE_DIR};PYTHONDONTWRITEBYTECODE=1")
endif()

# The benchmarks (`make benchmark`); the sanitizer build leaves them out.
option(TERMINUS_BENCHMARKS "Build the Google Benchmark suite" ON)
if(TERMINUS_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
