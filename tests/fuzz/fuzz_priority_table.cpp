// Fuzz target: priority tables (stem::semantics::PriorityTable::loadString over the default label
// set). An accepted table survives toYaml -> loadString with the same lookup.

#include <optional>

#include "fuzz_util.h"
#include "stem/semantics/priority_table.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const stem::LabelSet labels = stem::LabelSet::defaults();
  std::optional<stem::semantics::PriorityTable> table;
  stem::fuzz::expectParsesOrError([&] {
    table = stem::semantics::PriorityTable::loadString(std::string(stem::fuzz::asText(data, size)),
                                                       "fuzz.yaml", labels);
  });
  if (!table) return 0;
  // Not guarded: the YAML form of an accepted table must read back.
  const auto again = stem::semantics::PriorityTable::loadString(table->toYaml(), "toYaml", labels);
  if (again.lookup() != table->lookup() || again.target() != table->target()) {
    std::fprintf(stderr, "fuzz: priority table round trip changed the table\n");
    std::abort();
  }
  return 0;
}
