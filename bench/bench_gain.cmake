# bench_gain: frontier diffusion and semantic viewpoint gain per planning iteration along recorded
# flights in the built-in scenes, and the cost as the map grows (docs/benchmarks.md, "Semantic gain").
stem_add_bench(gain SOURCES ${CMAKE_CURRENT_LIST_DIR}/bench_gain.cpp
               DEPS stem::gain stem::frontier stem::perception stem::semantics stem::sim)
