// docs/parameters.md lists every key a method file accepts, and no key that it does not: the keys
// are taken from the reader itself (ConfigKeyRecorder), the documented ones from the table's first
// column.

#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>

#include "stem/core/config.h"
#include "stem/planner/planner_config.h"

namespace stem::planner {
namespace {

/// YAML text with every section of `sections` ("a", "a.b", ...) present as an empty map.
std::string emptySections(const std::set<std::string>& sections) {
  std::ostringstream out;
  for (const std::string& section : sections) {
    if (section.rfind("per_scene", 0) == 0) continue;  // per_scene repeats the same sections
    const auto depth = std::count(section.begin(), section.end(), '.');
    const std::string name = section.substr(section.rfind('.') + 1);
    out << std::string(2 * static_cast<std::size_t>(depth), ' ') << name << ":";
    // A section without nested sections is written as {}; one with them gets them below.
    const bool has_children = std::any_of(sections.begin(), sections.end(), [&](const auto& s) {
      return s.rfind(section + ".", 0) == 0;
    });
    out << (has_children ? "\n" : " {}\n");
  }
  return out.str();
}

/// Every key path the reader accepts (sections given as empty maps, until no new one appears).
std::set<std::string> acceptedKeys() {
  std::set<std::string> sections, values;
  for (int round = 0; round < 5; ++round) {
    ConfigKeyRecorder recorder;
    ConfigNode root = ConfigNode::loadString(emptySections(sections), "probe.yaml");
    PlannerConfig config;
    applyOverrides(config, root);
    values = recorder.values();
    if (recorder.sections() == sections) break;
    sections = recorder.sections();
  }
  std::set<std::string> out;
  for (const std::string& key : values)
    if (key.rfind("per_scene", 0) != 0) out.insert(key);
  return out;
}

/// Keys of the first column of docs/parameters.md: "`a.b`, `c`" documents a.b and a.c (a
/// name without a dot shares the section of the first one).
std::set<std::string> documentedKeys() {
  const std::string path = std::string(STEM_SOURCE_DIR) + "/docs/parameters.md";
  std::ifstream in(path);
  EXPECT_TRUE(in) << path;
  std::set<std::string> out;
  const std::regex code("`([^`]+)`");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("| `", 0) != 0) continue;
    const std::string first_column = line.substr(1, line.find('|', 1) - 1);
    std::string section;
    for (std::sregex_iterator it(first_column.begin(), first_column.end(), code), end; it != end;
         ++it) {
      const std::string name = (*it)[1];
      const auto dot = name.rfind('.');
      if (dot != std::string::npos) {
        section = name.substr(0, dot + 1);
        out.insert(name);
      } else {
        out.insert(section + name);
      }
    }
  }
  return out;
}

TEST(ParametersDoc, ListsEveryAcceptedKeyAndNoOther) {
  const std::set<std::string> accepted = acceptedKeys();
  const std::set<std::string> documented = documentedKeys();
  ASSERT_GT(accepted.size(), 40u);  // the probe reached every section
  for (const std::string& key : accepted) {
    EXPECT_TRUE(documented.count(key)) << key << " is accepted but not in docs/parameters.md";
  }
  for (const std::string& key : documented) {
    EXPECT_TRUE(accepted.count(key)) << key << " is in docs/parameters.md but not accepted";
  }
}

TEST(ConfigKeyRecorder, OneAtATime) {
  ConfigKeyRecorder first;
  EXPECT_THROW(ConfigKeyRecorder{}, Error);
}

}  // namespace
}  // namespace stem::planner
