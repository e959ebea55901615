# Opt-in benchmarks (STEM_BUILD_BENCH=ON, or the `bench` preset). Each bench_<module>.cmake adds one target.
file(GLOB bench_definitions CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(definition ${bench_definitions})
  include(${definition})
endforeach()
