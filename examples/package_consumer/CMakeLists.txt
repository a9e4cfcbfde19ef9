# A program outside the source tree that uses an installed terminus:
#   cmake -S examples/package_consumer -B consumer -DCMAKE_PREFIX_PATH=<install prefix>
cmake_minimum_required(VERSION 3.25)
project(terminus_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(terminus 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE terminus::terminus)
