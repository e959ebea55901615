# Someone else's project using an installed stem (tests/install/install_test.sh builds it).
cmake_minimum_required(VERSION 3.25)
project(stem_consumer LANGUAGES CXX)
find_package(stem 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE stem::planner stem::sim)
