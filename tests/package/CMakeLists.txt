# A program of a user's own, built against the installed package only (no shoal sources):
# tests/package/check.cmake installs shoal, configures this folder against it, builds and runs it.
cmake_minimum_required(VERSION 3.20)
project(shoal_consumer LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_EXTENSIONS OFF)

find_package(shoal 0.1 REQUIRED CONFIG)
add_executable(school_consumer consumer.cpp)
target_link_libraries(school_consumer PRIVATE shoal::core shoal::analysis)
