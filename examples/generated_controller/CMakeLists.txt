# A controller's loop around the generated PUMA560 planner (controller.cpp): MODEL_DIR is the
# folder `terminus generate diagrams/puma560_rmp.tdl --out MODEL_DIR --name puma560` wrote.
cmake_minimum_required(VERSION 3.16)
project(controller LANGUAGES CXX)
set(MODEL_DIR "" CACHE PATH "the folder terminus generate wrote the puma560 model into")
if(NOT EXISTS ${MODEL_DIR}/puma560.hpp)
  message(FATAL_ERROR "MODEL_DIR=${MODEL_DIR} holds no puma560.hpp: run terminus generate first")
endif()
add_subdirectory(${MODEL_DIR} model)
add_executable(controller controller.cpp)
target_link_libraries(controller PRIVATE puma560)
