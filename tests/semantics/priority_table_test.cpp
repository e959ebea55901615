#include "stem/semantics/priority_table.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <functional>
#include <string>

#include "stem/core/error.h"
#include "test_util.h"

namespace stem {
namespace {

using ::testing::HasSubstr;

using test::errorOf;

TEST(PriorityTable, EarthquakeMatchesOriginalTable) {
  const semantics::PriorityTable table = semantics::PriorityTable::earthquake();
  EXPECT_EQ(table.pMax(), 8);
  EXPECT_EQ(table.target(), "human");
  EXPECT_EQ(table.priority("human"), 8);
  EXPECT_EQ(table.priority("helmet"), 1);
  EXPECT_EQ(table.priority("blood"), 8);
  EXPECT_EQ(table.priority("radio"), 7);
  EXPECT_EQ(table.priority("dog"), 8);
  EXPECT_EQ(table.priority("ground"), 7);
  EXPECT_EQ(table.priority("headphones"), 2);
  EXPECT_EQ(table.priority("plant"), 4);
  // Segmentation value = label index + 1.
  EXPECT_EQ(table.priorityOfValue(0), 0);
  EXPECT_EQ(table.priorityOfValue(1), 8);
  EXPECT_EQ(table.priorityOfValue(2), 1);
  EXPECT_EQ(table.priorityOfValue(23), 4);
  ASSERT_EQ(table.lookup().size(), 24u);
}

TEST(PriorityTable, CaveAndHandcraftedDifferWhereTheOriginalDoes) {
  const semantics::PriorityTable cave = semantics::PriorityTable::cave();
  const semantics::PriorityTable hand = semantics::PriorityTable::handcrafted();
  EXPECT_EQ(cave.priority("dog"), 7);
  EXPECT_EQ(cave.priority("headphones"), 3);
  EXPECT_EQ(cave.priority("table"), 4);
  EXPECT_EQ(hand.priority("table"), 8);
  EXPECT_EQ(hand.priority("chair"), 5);
  for (const auto& name : semantics::PriorityTable::builtinNames()) {
    const semantics::PriorityTable table = semantics::PriorityTable::builtin(name);
    for (std::size_t v = 1; v < table.lookup().size(); ++v) {
      EXPECT_GE(table.lookup()[v], 1);
      EXPECT_LE(table.lookup()[v], table.pMax());
    }
    EXPECT_EQ(table.priority(table.target()), table.pMax());
  }
  EXPECT_THAT(errorOf([] { semantics::PriorityTable::builtin("forest"); }),
              HasSubstr("earthquake"));
}

TEST(PriorityTable, UnknownValuesAndUnlistedLabelsGetTheDefault) {
  semantics::PriorityTable table(LabelSet({"human", "dog", "ball"}), "dog", 5, 2);
  EXPECT_EQ(table.priority("dog"), 5);
  EXPECT_EQ(table.priority("human"), 2);
  EXPECT_EQ(table.priorityOfValue(3), 2);
  EXPECT_EQ(table.priorityOfValue(4), 2);      // outside the label set
  EXPECT_EQ(table.priorityOfValue(60000), 2);  // outside the label set
  table.set("ball", 4);
  EXPECT_EQ(table.priorityOfValue(3), 4);
  EXPECT_THAT(errorOf([&] { table.set("cat", 3); }), HasSubstr("unknown label 'cat'"));
  EXPECT_THAT(errorOf([&] { table.set("ball", 6); }), HasSubstr("[1, 5]"));
  EXPECT_THAT(errorOf([&] { table.set("ball", 0); }), HasSubstr("[1, 5]"));
  EXPECT_THAT(errorOf([&] { table.set("dog", 4); }), HasSubstr("p_max"));
  EXPECT_THAT(errorOf([&] { (void)table.priority("cat"); }), HasSubstr("cat"));
}

TEST(PriorityTable, ConstructorRejectsBadArguments) {
  EXPECT_THAT(errorOf([] { semantics::PriorityTable(LabelSet::defaults(), "human", 0); }),
              HasSubstr("p_max = 0"));
  EXPECT_THAT(errorOf([] { semantics::PriorityTable(LabelSet::defaults(), "human", 256); }),
              HasSubstr("p_max = 256"));
  EXPECT_THAT(errorOf([] { semantics::PriorityTable(LabelSet::defaults(), "cat", 8); }),
              HasSubstr("'cat'"));
  EXPECT_THAT(errorOf([] { semantics::PriorityTable(LabelSet::defaults(), "human", 8, 9); }),
              HasSubstr("default_priority = 9"));
  // p_max = 1 is legal: every label then has priority 1.
  const semantics::PriorityTable flat(LabelSet::defaults(), "human", 1);
  EXPECT_EQ(flat.priorityOfValue(1), 1);
  EXPECT_EQ(flat.priorityOfValue(5), 1);
}

TEST(PriorityTable, MaskReplacesLabelsByPriorityAndKeepsBackground) {
  const semantics::PriorityTable table = semantics::PriorityTable::earthquake();
  LabelImage labels(4, 2, 0);
  labels.at(0, 0) = 1;   // human
  labels.at(1, 0) = 2;   // helmet
  labels.at(2, 0) = 12;  // dog
  labels.at(3, 1) = 99;  // not a label: default
  const PriorityMask mask = table.mask(labels);
  ASSERT_TRUE(mask.sameShape(labels));
  EXPECT_EQ(mask.at(0, 0), 8);
  EXPECT_EQ(mask.at(1, 0), 1);
  EXPECT_EQ(mask.at(2, 0), 8);
  EXPECT_EQ(mask.at(3, 0), 0);
  EXPECT_EQ(mask.at(0, 1), 0);
  EXPECT_EQ(mask.at(3, 1), semantics::PriorityTable::kDefaultUnknownPriority);

  // Reusing an output buffer of another shape resizes it; of the same shape overwrites it.
  PriorityMask out(1, 1, 77);
  table.mask(labels, out);
  EXPECT_EQ(out.pixels(), mask.pixels());
  table.mask(LabelImage(4, 2, 0), out);
  for (auto p : out.pixels()) EXPECT_EQ(p, 0);
}

TEST(PriorityTable, YamlRoundTrip) {
  const semantics::PriorityTable table = semantics::PriorityTable::cave();
  const std::string yaml = table.toYaml();
  const semantics::PriorityTable back =
      semantics::PriorityTable::loadString(yaml, "roundtrip.yaml", table.labels());
  EXPECT_EQ(back.lookup(), table.lookup());
  EXPECT_EQ(back.target(), "human");
  EXPECT_EQ(back.pMax(), 8);

  std::vector<std::string> comments(table.labels().size());
  comments[1] = "s = 0.25";
  const std::string commented = table.toYaml(comments);
  EXPECT_THAT(commented, HasSubstr("# s = 0.25"));
  EXPECT_EQ(semantics::PriorityTable::loadString(commented, "c.yaml", table.labels()).lookup(),
            table.lookup());
}

TEST(PriorityTable, YamlDefaultsAndPartialTables) {
  const LabelSet labels({"human", "dog", "ball", "wall"});
  const semantics::PriorityTable table = semantics::PriorityTable::loadString(
      "target: human\npriorities:\n  dog: 7\n  human: 8\n", "t.yaml", labels);
  EXPECT_EQ(table.pMax(), 8);
  EXPECT_EQ(table.priority("dog"), 7);
  EXPECT_EQ(table.priority("ball"), semantics::PriorityTable::kDefaultUnknownPriority);
  const semantics::PriorityTable other = semantics::PriorityTable::loadString(
      "p_max: 4\ndefault_priority: 2\ntarget: ball\n", "u.yaml", labels);
  EXPECT_EQ(other.priority("ball"), 4);
  EXPECT_EQ(other.priority("wall"), 2);
}

TEST(PriorityTable, YamlErrorsNameFileAndKey) {
  const LabelSet labels = LabelSet::defaults();
  auto load = [&](const std::string& text) {
    return errorOf([&] { semantics::PriorityTable::loadString(text, "bad.yaml", labels); });
  };
  EXPECT_THAT(load("target: human\npriorities:\n  cat: 3\n"),
              HasSubstr("bad.yaml: priorities.cat: unknown label 'cat'"));
  EXPECT_THAT(load("target: human\npriorities:\n  dog: 9\n"),
              HasSubstr("bad.yaml: priorities.dog = 9"));
  EXPECT_THAT(load("target: human\npriorities:\n  dog: 0\n"), HasSubstr("priorities.dog = 0"));
  EXPECT_THAT(load("target: human\npriorities:\n  dog: -3\n"), HasSubstr("priorities.dog = -3"));
  EXPECT_THAT(load("target: human\npriorities:\n  dog: 2.5\n"),
              HasSubstr("bad.yaml: priorities.dog: expected an integer"));
  EXPECT_THAT(load("target: human\npriorities:\n  dog: high\n"),
              HasSubstr("priorities.dog: expected an integer"));
  EXPECT_THAT(load("target: human\npriorities:\n  human: 3\n"),
              HasSubstr("must have priority p_max"));
  EXPECT_THAT(load("p_max: 0\ntarget: human\n"), HasSubstr("bad.yaml: p_max = 0"));
  EXPECT_THAT(load("p_max: -2\ntarget: human\n"), HasSubstr("p_max = -2"));
  EXPECT_THAT(load("p_max: 1.5\ntarget: human\n"), HasSubstr("p_max: expected an integer"));
  EXPECT_THAT(load("p_max: 8\n"), HasSubstr("bad.yaml: target: required key is missing"));
  EXPECT_THAT(load("target: cat\n"), HasSubstr("target = 'cat'"));
  EXPECT_THAT(load("target: human\npmax: 8\n"), HasSubstr("pmax"));
  EXPECT_THAT(load("target: human\ndefault_priority: 9\n"), HasSubstr("default_priority = 9"));
  EXPECT_THAT(load("target: human\npriorities: [1, 2]\n"), HasSubstr("priorities"));
  EXPECT_THAT(errorOf([&] { semantics::PriorityTable::loadFile("/nonexistent/p.yaml", labels); }),
              HasSubstr("/nonexistent/p.yaml"));
}

TEST(LabelFile, ReadsLinesAndRejectsBadFiles) {
  const std::string path = ::testing::TempDir() + "/stem_labels_test.txt";
  {
    std::ofstream out(path);
    out << "# labels\nhuman\n  dog \n\nball\r\n";
  }
  const LabelSet labels = semantics::loadLabelFile(path);
  ASSERT_EQ(labels.size(), 3u);
  EXPECT_EQ(labels.name(1), "dog");
  EXPECT_EQ(labels.name(2), "ball");
  {
    std::ofstream out(path);
    out << "human\ndog\nhuman\n";
  }
  EXPECT_THAT(errorOf([&] { semantics::loadLabelFile(path); }),
              HasSubstr(":3: duplicate label 'human'"));
  {
    std::ofstream out(path);
    out << "# nothing\n\n";
  }
  EXPECT_THAT(errorOf([&] { semantics::loadLabelFile(path); }), HasSubstr("no labels"));
  std::remove(path.c_str());
  EXPECT_THAT(errorOf([&] { semantics::loadLabelFile("/nonexistent/labels.txt"); }),
              HasSubstr("/nonexistent/labels.txt: cannot open"));
}

}  // namespace
}  // namespace stem
