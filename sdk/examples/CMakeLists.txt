# Building firmware against an installed vlp SDK:
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=/path/to/prefix && cmake --build build
cmake_minimum_required(VERSION 3.25)
project(vlp_minimal_robot LANGUAGES CXX)

find_package(vlp REQUIRED)

add_executable(minimal_robot minimal_robot.cpp)
target_link_libraries(minimal_robot PRIVATE vlp::sdk)
