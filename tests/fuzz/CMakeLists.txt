# Fuzz targets of every parser (docs/robustness.md). Each fuzz_<name>.cpp defines
# LLVMFuzzerTestOneInput and has a seed corpus corpus/<name>/ (plus dict/<name>.dict where the
# format has keywords); inputs that once crashed stay in the corpus as regression tests.
#  * STEM_FUZZ (preset `fuzz`, clang): libFuzzer executables fuzz_<name>, all built by the target
#    fuzz_targets; `make fuzz` runs them (scripts/run-fuzz.sh).
#  * builds with tests (dev, ci, asan; gcc): fuzz_corpus_<name> runs its corpus once through the
#    same entry point (corpus_driver.cpp), registered with ctest as fuzz_corpus.<name>, label fuzz.
set(STEM_FUZZ_TARGETS scene_yaml sdf mesh pcd tsplib route_file safetensors wordpiece
                      priority_table method_config bench_manifest)
set(app_dir ${PROJECT_SOURCE_DIR}/apps/stem)

function(stem_fuzz_link target name)
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  stem_apply_warnings(${target})
  if(name MATCHES "^(scene_yaml|sdf|mesh|pcd)$")
    target_link_libraries(${target} PRIVATE stem::sim)
  elseif(name MATCHES "^(tsplib|route_file)$")
    target_link_libraries(${target} PRIVATE stem::route)
  elseif(name MATCHES "^(safetensors|wordpiece|priority_table)$")
    target_link_libraries(${target} PRIVATE stem::semantics)
  elseif(name STREQUAL "method_config")
    target_link_libraries(${target} PRIVATE stem::planner)
  elseif(name STREQUAL "bench_manifest")
    target_sources(${target} PRIVATE ${app_dir}/bench_runner.cpp ${app_dir}/bench_config.cpp
                                     ${app_dir}/bench_reports.cpp ${app_dir}/bench_common.cpp
                                     ${app_dir}/bench_plots.cpp
                                     ${app_dir}/mission_output.cpp ${app_dir}/topdown_plot.cpp)
    target_include_directories(${target} PRIVATE ${app_dir})
    target_link_libraries(${target} PRIVATE stem::mission nlohmann_json::nlohmann_json
                                            PkgConfig::PLPLOT)
    target_compile_definitions(${target} PRIVATE STEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  endif()
endfunction()

if(STEM_FUZZ)
  add_custom_target(fuzz_targets)
  foreach(name ${STEM_FUZZ_TARGETS})
    add_executable(fuzz_${name} fuzz_${name}.cpp)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    stem_fuzz_link(fuzz_${name} ${name})
    add_dependencies(fuzz_targets fuzz_${name})
  endforeach()
endif()

if(STEM_BUILD_TESTS AND NOT STEM_FUZZ)
  foreach(name ${STEM_FUZZ_TARGETS})
    add_executable(fuzz_corpus_${name} fuzz_${name}.cpp corpus_driver.cpp)
    stem_fuzz_link(fuzz_corpus_${name} ${name})
    add_test(NAME fuzz_corpus.${name}
             COMMAND fuzz_corpus_${name} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
    set_tests_properties(fuzz_corpus.${name} PROPERTIES LABELS fuzz TIMEOUT 300)
  endforeach()
endif()
