# Tests of the `stem` app's reusable parts (the bench runner): the app sources they need are
# compiled into the test because the app itself is an executable.
if(NOT TARGET stem_mission)
  return()
endif()
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
set(app_dir ${PROJECT_SOURCE_DIR}/apps/stem)
add_executable(test_apps ${sources}
  ${app_dir}/bench_runner.cpp ${app_dir}/bench_plots.cpp
  ${app_dir}/mission_output.cpp ${app_dir}/topdown_plot.cpp)
target_include_directories(test_apps PRIVATE ${app_dir} ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(test_apps PRIVATE stem::mission nlohmann_json::nlohmann_json PkgConfig::PLPLOT
  GTest::gtest GTest::gmock GTest::gtest_main)
target_compile_definitions(test_apps PRIVATE
  STEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  STEM_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
stem_apply_warnings(test_apps)
gtest_discover_tests(test_apps DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
