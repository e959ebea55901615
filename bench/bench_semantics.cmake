# bench_semantics: BERT forward pass (base/large shapes, random weights), GloVe cache open and
# lookups, JSON -> binary conversion of the real GloVe vectors (docs/benchmarks.md, "Semantics").
stem_add_bench(semantics SOURCES ${CMAKE_CURRENT_LIST_DIR}/bench_semantics.cpp DEPS stem::semantics)
