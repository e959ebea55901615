# Tests of the `stem` app's reusable parts (the bench runner): the app sources they need are
# compiled into the test because the app itself is an executable.
if(NOT TARGET stem_mission)
  return()
endif()
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
set(app_dir ${PROJECT_SOURCE_DIR}/apps/stem)
add_executable(test_apps ${sources}
  ${app_dir}/bench_runner.cpp ${app_dir}/bench_config.cpp ${app_dir}/bench_reports.cpp
  ${app_dir}/bench_common.cpp ${app_dir}/bench_plots.cpp
  ${app_dir}/mission_output.cpp ${app_dir}/topdown_plot.cpp ${app_dir}/view_server.cpp)
target_include_directories(test_apps PRIVATE ${app_dir} ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(test_apps PRIVATE stem::mission nlohmann_json::nlohmann_json PkgConfig::PLPLOT
  PkgConfig::HTTPLIB
  GTest::gtest GTest::gmock GTest::gtest_main)
target_compile_definitions(test_apps PRIVATE
  STEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  STEM_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
stem_apply_warnings(test_apps)
gtest_discover_tests(test_apps DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

# The command line itself: bad input is a clear error before anything is written.
if(TARGET stem)
  add_test(NAME stem_bench_cli.unknown_preset
           COMMAND stem bench --preset paper-comparisons --out ${CMAKE_CURRENT_BINARY_DIR}/cli_bad_preset)
  set_tests_properties(stem_bench_cli.unknown_preset PROPERTIES
    PASS_REGULAR_EXPRESSION "unknown preset 'paper-comparisons' \\(accepted: paper-comparison")
  add_test(NAME stem_bench_cli.unknown_method
           COMMAND stem bench --scenes earthquake --methods stem,fuel --out ${CMAKE_CURRENT_BINARY_DIR}/cli_bad_method)
  set_tests_properties(stem_bench_cli.unknown_method PROPERTIES
    PASS_REGULAR_EXPRESSION "method 'fuel'")
  add_test(NAME stem_bench_cli.bad_shard
           COMMAND stem bench --preset paper --shard 0/4 --out ${CMAKE_CURRENT_BINARY_DIR}/cli_bad_shard)
  set_tests_properties(stem_bench_cli.bad_shard PROPERTIES
    PASS_REGULAR_EXPRESSION "--shard '0/4': expected 1 <= i <= n")
endif()

# SIGKILL mid-run, then resume: no finished episode is lost or recomputed (issue 17).
if(TARGET stem)
  add_test(NAME stem_bench_cli.sigkill_resume
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bench_sigkill_resume.sh $<TARGET_FILE:stem>
                   ${PROJECT_SOURCE_DIR}/tests/data/mission/room.yaml
                   ${CMAKE_CURRENT_BINARY_DIR}/sigkill_bench)
  set_tests_properties(stem_bench_cli.sigkill_resume PROPERTIES TIMEOUT 600)
endif()

# Imported worlds (issue 16): one spelling of the scene-file options in run, scene and bench
# (--search-path, --label-map; --model-path and --labels are aliases), an .sdf world by a relative
# path, a target bound through the label map, a self-contained YAML scene.
if(TARGET stem)
  set(world_dir ${PROJECT_SOURCE_DIR}/tests/data/worlds/rubble_room)
  set(world_targets "target label: 'human' \\(value 1\\), objects: lying_human::body lying_human::marker_1_1 lying_human::marker_1_2")
  add_test(NAME stem_scene_cli.sdf_relative_path
           COMMAND stem scene info rubble_room.sdf --search-path models --label-map labels.yaml
           WORKING_DIRECTORY ${world_dir})
  set_tests_properties(stem_scene_cli.sdf_relative_path PROPERTIES
    PASS_REGULAR_EXPRESSION "${world_targets}.*valid for an episode: yes")
  add_test(NAME stem_scene_cli.old_spelling
           COMMAND stem scene info rubble_room.sdf --model-path models --labels labels.yaml
           WORKING_DIRECTORY ${world_dir})
  set_tests_properties(stem_scene_cli.old_spelling PROPERTIES
    PASS_REGULAR_EXPRESSION "${world_targets}")
  add_test(NAME stem_scene_cli.self_contained_yaml
           COMMAND stem scene info ${world_dir}/rubble_room.yaml)
  set_tests_properties(stem_scene_cli.self_contained_yaml PROPERTIES
    PASS_REGULAR_EXPRESSION "${world_targets}.*labels: blood x1 dog x1 human x4 rubble x4")
  add_test(NAME stem_scene_cli.missing_models
           COMMAND stem scene info rubble_room.sdf WORKING_DIRECTORY ${world_dir})
  set_tests_properties(stem_scene_cli.missing_models PROPERTIES
    PASS_REGULAR_EXPRESSION "stem scene: error: rubble_room.sdf: SDF error")
  add_test(NAME stem_run_cli.imported_world
           COMMAND stem run --scene rubble_room.sdf --search-path models --label-map labels.yaml
                   --time-limit 4 --quiet --out ${CMAKE_CURRENT_BINARY_DIR}/cli_run_world
           WORKING_DIRECTORY ${world_dir})
  set_tests_properties(stem_run_cli.imported_world PROPERTIES
    PASS_REGULAR_EXPRESSION "scene rubble_room \\| method stem \\| seed 0")
  add_test(NAME stem_run_cli.old_spelling
           COMMAND stem run --scene rubble_room.sdf --model-path models --labels labels.yaml
                   --time-limit 2 --quiet --out ${CMAKE_CURRENT_BINARY_DIR}/cli_run_world_old
           WORKING_DIRECTORY ${world_dir})
  set_tests_properties(stem_run_cli.old_spelling PROPERTIES
    PASS_REGULAR_EXPRESSION "scene rubble_room \\| method stem \\| seed 0")
  # A bench directory refuses results of another configuration: start from none (a method file
  # changed since the last ctest run in this build tree would fail the tests otherwise).
  add_test(NAME stem_bench_cli.clean_outputs
           COMMAND ${CMAKE_COMMAND} -E rm -rf ${CMAKE_CURRENT_BINARY_DIR}/cli_bench_world
                   ${CMAKE_CURRENT_BINARY_DIR}/cli_bench_world_old)
  set_tests_properties(stem_bench_cli.clean_outputs PROPERTIES FIXTURES_SETUP cli_bench_outputs)
  add_test(NAME stem_bench_cli.imported_world
           COMMAND stem bench --scenes rubble_room.sdf --methods stem --trials 1
                   --time-limit 3 --search-path models --label-map labels.yaml --quiet --no-plots
                   --out ${CMAKE_CURRENT_BINARY_DIR}/cli_bench_world
           WORKING_DIRECTORY ${world_dir})
  set_tests_properties(stem_bench_cli.imported_world PROPERTIES
    PASS_REGULAR_EXPRESSION "0 remaining of 1" FIXTURES_REQUIRED cli_bench_outputs)
  add_test(NAME stem_bench_cli.imported_world_old_spelling
           COMMAND stem bench --scenes rubble_room.sdf --methods stem --trials 1
                   --time-limit 3 --model-path models --labels labels.yaml --quiet --no-plots
                   --out ${CMAKE_CURRENT_BINARY_DIR}/cli_bench_world_old
           WORKING_DIRECTORY ${world_dir})
  set_tests_properties(stem_bench_cli.imported_world_old_spelling PROPERTIES
    PASS_REGULAR_EXPRESSION "0 remaining of 1" FIXTURES_REQUIRED cli_bench_outputs)
endif()
