#include "stem/core/config.h"

#include <gtest/gtest.h>

#include <functional>

namespace stem {
namespace {

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(ConfigNode, ReadsValuesAndNestedMaps) {
  ConfigNode root = ConfigNode::loadString("a: 1.5\nname: x\nmap:\n  resolution_m: 0.2\n  p: [1, 2, 3]\n", "test.yaml");
  double a = 0;
  EXPECT_TRUE(root.read("a", a));
  EXPECT_EQ(a, 1.5);
  EXPECT_EQ(root.require<std::string>("name"), "x");
  int missing = 7;
  EXPECT_FALSE(root.read("missing", missing));
  EXPECT_EQ(missing, 7);
  auto map = root.child("map");
  ASSERT_TRUE(map.has_value());
  double r = 0;
  map->read("resolution_m", r);
  Vec3 p;
  EXPECT_TRUE(map->readVec3("p", p));
  EXPECT_EQ(p, Vec3(1, 2, 3));
  EXPECT_NO_THROW(map->finish());
  EXPECT_NO_THROW(root.finish());
}

TEST(ConfigNode, UnknownKeysNameFileAndPath) {
  ConfigNode root = ConfigNode::loadString("map:\n  resolution_m: 0.1\n  resoltion: 3\n", "cfg.yaml");
  auto map = root.child("map");
  double r = 0;
  map->read("resolution_m", r);
  const std::string message = errorOf([&] { map->finish(); });
  EXPECT_NE(message.find("cfg.yaml"), std::string::npos) << message;
  EXPECT_NE(message.find("map.resoltion"), std::string::npos) << message;
  EXPECT_NE(message.find("resolution_m"), std::string::npos) << message;
}

TEST(ConfigNode, TypeErrorsAndBadFiles) {
  ConfigNode root = ConfigNode::loadString("r: abc\nv: [1, 2]\nm: 3\n", "t.yaml");
  double r = 0;
  const std::string message = errorOf([&] { root.read("r", r); });
  EXPECT_NE(message.find("t.yaml: r: expected a number, got 'abc'"), std::string::npos) << message;
  Vec3 v;
  EXPECT_THROW(root.readVec3("v", v), Error);
  EXPECT_THROW(root.child("m"), Error);
  EXPECT_THROW(root.require<int>("nothing"), Error);
  EXPECT_THROW(ConfigNode::loadString("a: [1, 2", "broken.yaml"), Error);
  EXPECT_THROW(ConfigNode::loadString("- 1\n- 2\n", "list.yaml"), Error);
  const std::string missing = errorOf([] { ConfigNode::loadFile("/nonexistent/stem.yaml"); });
  EXPECT_NE(missing.find("/nonexistent/stem.yaml"), std::string::npos);
}

}  // namespace
}  // namespace stem
