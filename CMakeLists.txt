cmake_minimum_required(VERSION 3.25)
project(stem VERSION 0.1.0 LANGUAGES CXX DESCRIPTION "Semantic target search and exploration for MAVs")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(STEM_BUILD_TESTS "Build the gtest suites" ON)
option(STEM_BUILD_BENCH "Build the google-benchmark targets (bench_*)" OFF)
option(STEM_WARNINGS_AS_ERRORS "Treat compiler warnings as errors (on in CI)" OFF)
option(STEM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(StemWarnings)
include(StemSanitizers)
include(StemDependencies)
include(StemModule)

# Absolute paths the code may need at run time (built-in scenes, configs, test data).
set(STEM_SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR})

if(STEM_BUILD_TESTS)
  enable_testing()
  include(GoogleTest)
endif()

# Modules in dependency order (ARCHITECTURE.md). A module is added once its directory has a CMakeLists.txt.
set(STEM_MODULES core semantics map perception frontier gain route motion planner sim mission)
add_subdirectory(src)
add_subdirectory(web)
add_subdirectory(apps)
if(STEM_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(STEM_BUILD_BENCH)
  add_subdirectory(bench)
endif()
