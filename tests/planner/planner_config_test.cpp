// Cross-field rules of PlannerConfig::validate.

#include "stem/planner/planner_config.h"

#include <gtest/gtest.h>

#include <string>

#include "stem/core/error.h"

namespace stem::planner {
namespace {

std::string errorOf(const PlannerConfig& config) {
  try {
    config.validate();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

// p_max has one source, priority.p_max: a method file sets it for the diffusion too, and a config
// built in code that lets the two differ is refused.
TEST(PlannerConfig, PMaxHasOneSource) {
  ConfigNode file = ConfigNode::loadString("priority: {p_max: 6}\n", "method.yaml");
  PlannerConfig config = loadMethod("stem-paper");
  applyOverrides(config, file);
  EXPECT_EQ(config.gain.diffusion.p_max, 6);
  EXPECT_EQ(errorOf(config), "");
  config.gain.diffusion.p_max = 8;
  EXPECT_NE(errorOf(config).find("gain.diffusion.p_max"), std::string::npos) << errorOf(config);
}

// A semantic range below the map's would silently be the map's range (the planner takes the
// larger).
TEST(PlannerConfig, SemanticRangeIsZeroOrReachesTheMapRange) {
  PlannerConfig config = loadMethod("stem");
  config.search.semantic_range_m = 0.0;
  EXPECT_EQ(errorOf(config), "");
  config.search.semantic_range_m = config.map.max_ray_length_m;
  EXPECT_EQ(errorOf(config), "");
  config.search.semantic_range_m = 0.5 * config.map.max_ray_length_m;
  EXPECT_NE(errorOf(config).find("search.semantic_range_m"), std::string::npos) << errorOf(config);
}

}  // namespace
}  // namespace stem::planner
