# Route solvers: planner-sized WMLP instances and the TSPLIB literature set (closed MLP, TSP).
# scripts/bench_route_table.py runs it and writes the table of docs/benchmarks.md.
stem_add_bench(route SOURCES ${CMAKE_CURRENT_LIST_DIR}/bench_route.cpp DEPS stem::route)
