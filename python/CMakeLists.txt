# The Python package `terminus`: the extension module _terminus (pybind11) and the package
# around it. In the build tree it is importable from build/python (PYTHONPATH); `cmake
# --install` puts it in the prefix's site-packages (lib/python3.X/dist-packages, as Debian's
# python3 looks for it under /usr/local).
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.10 REQUIRED CONFIG)

pybind11_add_module(_terminus NO_EXTRAS module.cpp)
target_link_libraries(_terminus PRIVATE terminus)
target_include_directories(_terminus PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_options(_terminus PRIVATE ${TERMINUS_WARNINGS})
set_target_properties(_terminus PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python/terminus)
foreach(file __init__.py _terminus.pyi)
  configure_file(terminus/${file} ${PROJECT_BINARY_DIR}/python/terminus/${file} COPYONLY)
endforeach()

set(TERMINUS_PYTHON_INSTALL_DIR "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages"
    CACHE STRING "Where cmake --install puts the Python package, under the prefix")
# `use` finds the installed library of subsystems from the module's own place (module.cpp).
file(RELATIVE_PATH TERMINUS_LIBRARY_FROM_MODULE ${CMAKE_INSTALL_PREFIX}/${TERMINUS_PYTHON_INSTALL_DIR}/terminus
     ${CMAKE_INSTALL_FULL_DATADIR}/terminus/lib)
target_compile_definitions(_terminus PRIVATE TERMINUS_LIBRARY_FROM_MODULE="${TERMINUS_LIBRARY_FROM_MODULE}")
install(TARGETS _terminus LIBRARY DESTINATION ${TERMINUS_PYTHON_INSTALL_DIR}/terminus)
install(FILES terminus/__init__.py terminus/_terminus.pyi DESTINATION ${TERMINUS_PYTHON_INSTALL_DIR}/terminus)
