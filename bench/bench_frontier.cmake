# bench_frontier: frontier update + viewpoint sampling per frame along recorded flights in the
# built-in scenes, the same in a map 8x larger in volume, and the incremental travel-time matrix
# (docs/benchmarks.md, "Frontiers").
stem_add_bench(frontier SOURCES ${CMAKE_CURRENT_LIST_DIR}/bench_frontier.cpp
               DEPS stem::frontier stem::planner stem::sim)
target_include_directories(bench_frontier PRIVATE ${PROJECT_SOURCE_DIR}/tests)
