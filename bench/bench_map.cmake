# bench_map: stem depth integration vs OctoMap insertPointCloud (docs/benchmarks.md, "Mapping").
stem_add_bench(map SOURCES ${CMAKE_CURRENT_LIST_DIR}/bench_map.cpp DEPS stem::map ${OCTOMAP_LIBRARIES})
target_include_directories(bench_map SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
target_include_directories(bench_map PRIVATE ${PROJECT_SOURCE_DIR}/tests)
