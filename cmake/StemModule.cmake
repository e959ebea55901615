# stem_add_module(<name> [DEPS <targets>...] [PRIVATE_DEPS <targets>...])
#   One static library per module from the .cpp files in src/stem/<name>/, exported as stem::<name>
#   (in this build and, installed, through find_package(stem)). Headers are included as
#   "stem/<name>/<file>.h"; `cmake --install` puts the library in lib/ (libstem_<name>.a) and the
#   headers in include/stem/<name>/ (cmake/StemInstall.cmake).
function(stem_add_module name)
  cmake_parse_arguments(ARG "" "" "DEPS;PRIVATE_DEPS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  add_library(stem_${name} STATIC ${sources})
  add_library(stem::${name} ALIAS stem_${name})
  set_target_properties(stem_${name} PROPERTIES EXPORT_NAME ${name})
  target_include_directories(stem_${name} PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/src>
                                                 $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(stem_${name} PUBLIC ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  # The headers need C++20 (std::span ...). Installed consumers inherit it; in this build every
  # target is C++20 (CMAKE_CXX_STANDARD) except the ROS 1 adapter's C++17 side (ros/CMakeLists.txt),
  # which includes only headers that compile as C++17.
  target_compile_features(stem_${name} PUBLIC $<INSTALL_INTERFACE:cxx_std_20>)
  target_compile_definitions(stem_${name} PRIVATE STEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  stem_apply_warnings(stem_${name})
  install(TARGETS stem_${name} EXPORT stemTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/stem/${name}
          FILES_MATCHING PATTERN "*.h")
  set_property(GLOBAL APPEND PROPERTY STEM_INSTALLED_MODULES ${name})
endfunction()

# stem_add_test(<module> [DEPS <targets>...])
#   One gtest executable test_<module> from tests/<module>/*.cpp, registered with ctest.
#   STEM_SOURCE_DIR and STEM_TEST_DATA_DIR are defined for locating fixtures.
function(stem_add_test module)
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  add_executable(test_${module} ${sources})
  target_link_libraries(test_${module} PRIVATE stem::${module} ${ARG_DEPS} GTest::gtest GTest::gmock GTest::gtest_main)
  target_include_directories(test_${module} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(test_${module} PRIVATE
    STEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    STEM_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
  stem_apply_warnings(test_${module})
  gtest_discover_tests(test_${module} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

# stem_add_bench(<name> SOURCES <files>... DEPS <targets>...)
#   A google-benchmark executable bench_<name> (built only with STEM_BUILD_BENCH=ON).
function(stem_add_bench name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(bench_${name} ${ARG_SOURCES})
  target_link_libraries(bench_${name} PRIVATE ${ARG_DEPS} benchmark::benchmark)
  target_compile_definitions(bench_${name} PRIVATE STEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  stem_apply_warnings(bench_${name})
endfunction()
