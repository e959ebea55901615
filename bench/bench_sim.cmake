stem_add_bench(sim SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/bench_sim.cpp DEPS stem::sim)
