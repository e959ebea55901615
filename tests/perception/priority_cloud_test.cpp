#include "stem/perception/priority_cloud.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "map/analytic_scene.h"
#include "stem/core/error.h"
#include "stem/core/random.h"

namespace stem {
namespace {

using test::levelCamera;

TEST(BackProjection, LabelledValidPixelsBecomeWorldPoints) {
  CameraIntrinsics intrinsics;
  intrinsics.width = 8;
  intrinsics.height = 4;
  intrinsics.fx = intrinsics.fy = 10.0;
  intrinsics.cx = 4.0;
  intrinsics.cy = 2.0;
  perception::BackProjectionConfig config;
  config.pixel_skip = 1;
  config.border_margin_px = 0;
  DepthImage depth(8, 4, 1.0f);
  PriorityMask mask(8, 4, 0);
  mask.at(4, 2) = 5;  // straight ahead at 1 m
  mask.at(0, 0) = 3;
  depth.at(0, 0) = std::numeric_limits<float>::quiet_NaN();  // invalid depth: dropped
  mask.at(1, 0) = 3;
  depth.at(1, 0) = 0.0f;  // no return: dropped
  mask.at(2, 0) = 3;
  depth.at(2, 0) = 0.1f;  // too close: dropped
  mask.at(3, 0) = 3;
  depth.at(3, 0) = 4.0f;  // beyond max range: dropped
  mask.at(7, 3) = 2;
  depth.at(7, 3) = 2.0f;  // kept
  const Transform T_W_C = levelCamera(Vec3(1, 2, 1), 0.0);
  const map::PriorityCloud cloud =
      perception::backProjectPriorityMask(depth, mask, intrinsics, T_W_C, config);
  ASSERT_EQ(cloud.size(), 2u);
  EXPECT_TRUE(cloud[0].p_W.isApprox(Vec3(2, 2, 1)));
  EXPECT_FLOAT_EQ(cloud[0].priority, 5.0f);
  // Pixel (7, 3): ray (0.3, 0.1, 1) * 2 in C = right 0.6, down 0.2, forward 2.
  EXPECT_TRUE(cloud[1].p_W.isApprox(Vec3(3, 2 - 0.6, 1 - 0.2)));
  EXPECT_FLOAT_EQ(cloud[1].priority, 2.0f);
}

TEST(BackProjection, SamplingMatchesTheOccupancySkipAndMargin) {
  const CameraIntrinsics intrinsics;
  const DepthImage depth(848, 480, 1.5f);
  const PriorityMask mask(848, 480, 1);
  const map::PriorityCloud cloud = perception::backProjectPriorityMask(
      depth, mask, intrinsics, levelCamera(Vec3::Zero(), 0.0),
      perception::BackProjectionConfig::fromOccupancy(map::OccupancyConfig{}));
  EXPECT_EQ(cloud.size(), 119u * 211u);
}

TEST(BackProjection, BadInputThrows) {
  const CameraIntrinsics intrinsics;
  const Transform T = levelCamera(Vec3::Zero(), 0.0);
  EXPECT_THROW(perception::backProjectPriorityMask(DepthImage(), PriorityMask(), intrinsics, T),
               Error);
  EXPECT_THROW(perception::backProjectPriorityMask(DepthImage(848, 480), PriorityMask(840, 480),
                                                   intrinsics, T),
               Error);
  EXPECT_THROW(perception::backProjectPriorityMask(DepthImage(640, 480), PriorityMask(640, 480),
                                                   intrinsics, T),
               Error);
  CameraIntrinsics zero = intrinsics;
  zero.fy = 0.0;
  EXPECT_THROW(
      perception::backProjectPriorityMask(DepthImage(848, 480), PriorityMask(848, 480), zero, T),
      Error);
  Transform bad = T;
  bad.translation().z() = std::numeric_limits<double>::infinity();
  EXPECT_THROW(perception::backProjectPriorityMask(DepthImage(848, 480), PriorityMask(848, 480),
                                                   intrinsics, bad),
               Error);
  perception::BackProjectionConfig config;
  config.pixel_skip = 0;
  EXPECT_THROW(config.validate(), Error);
}

TEST(VoxelGridFilter, AveragesPerLeaf) {
  const map::PriorityCloud cloud = {{Vec3(0.01, 0.01, 0.01), 2.0f},
                                    {Vec3(0.05, 0.03, 0.07), 4.0f},
                                    {Vec3(0.15, 0.01, 0.01), 8.0f},
                                    {Vec3(-0.01, 0.01, 0.01), 1.0f}};
  const map::PriorityCloud out = perception::voxelGridFilter(cloud, 0.1);
  ASSERT_EQ(out.size(), 3u);
  EXPECT_TRUE(out[0].p_W.isApprox(Vec3(-0.01, 0.01, 0.01)));
  EXPECT_TRUE(out[1].p_W.isApprox(Vec3(0.03, 0.02, 0.04)));
  EXPECT_FLOAT_EQ(out[1].priority, 3.0f);
  EXPECT_FLOAT_EQ(out[2].priority, 8.0f);
  EXPECT_THROW(perception::voxelGridFilter(cloud, 0.0), Error);
  EXPECT_TRUE(perception::voxelGridFilter({}, 0.1).empty());
}

/// A noisy plane patch plus isolated far points.
map::PriorityCloud planeWithOutliers(Random& random, int plane_points, int outliers) {
  map::PriorityCloud cloud;
  for (int i = 0; i < plane_points; ++i) {
    cloud.push_back(
        {Vec3(random.uniform(0, 2), random.uniform(0, 2), 1.0 + random.normal(0, 0.005)), 3.0f});
  }
  for (int i = 0; i < outliers; ++i) {
    // Isolated: 0.5 to 0.65 m off the plane, alternating sides, 0.13 m apart in x, so no other
    // point lies within 0.26 m of an outlier.
    const double side = i % 2 == 0 ? 1.0 : -1.0;
    cloud.push_back(
        {Vec3(0.05 + 0.13 * i, random.uniform(0, 2), 1.0 + side * (0.5 + 0.05 * (i % 4))), 7.0f});
  }
  return cloud;
}

TEST(OutlierRemoval, StatisticalKeepsAPlaneAndDropsIsolatedPoints) {
  Random random(4);
  const map::PriorityCloud cloud = planeWithOutliers(random, 3000, 15);
  const map::PriorityCloud out = perception::removeStatisticalOutliers(cloud, 10, 2.0);
  int plane = 0;
  for (const map::PriorityPoint& p : out) {
    EXPECT_NEAR(p.p_W.z(), 1.0, 0.05) << "an isolated point survived";
    plane += p.priority == 3.0f ? 1 : 0;
  }
  EXPECT_GE(plane, 2850);  // >= 95 % of the plane kept
  EXPECT_THROW(perception::removeStatisticalOutliers(cloud, 0, 1.0), Error);
  EXPECT_THROW(perception::removeStatisticalOutliers(cloud, 5, -1.0), Error);
  // Small clouds are returned unchanged.
  EXPECT_EQ(perception::removeStatisticalOutliers(
                map::PriorityCloud(cloud.begin(), cloud.begin() + 5), 10, 1.0)
                .size(),
            5u);
}

TEST(OutlierRemoval, RadiusKeepsAPlaneAndDropsIsolatedPoints) {
  Random random(5);
  const map::PriorityCloud cloud = planeWithOutliers(random, 3000, 15);
  const map::PriorityCloud out = perception::removeRadiusOutliers(cloud, 0.2, 3);
  EXPECT_EQ(out.size(), 3000u);
  for (const map::PriorityPoint& p : out) EXPECT_FLOAT_EQ(p.priority, 3.0f);
  EXPECT_THROW(perception::removeRadiusOutliers(cloud, 0.0, 3), Error);
}

TEST(FilterPipeline, DefaultAndOriginalPresets) {
  Random random(6);
  const map::PriorityCloud cloud = planeWithOutliers(random, 5000, 10);
  for (const perception::PriorityCloudFilterConfig& config :
       {perception::PriorityCloudFilterConfig{},
        perception::PriorityCloudFilterConfig::stemOriginal()}) {
    const map::PriorityCloud out = perception::filterPriorityCloud(cloud, config);
    EXPECT_GT(out.size(), 400u) << toString(config.outlier_filter);  // 2x2 m / 0.08^2 = 625 leaves
    EXPECT_LE(out.size(), 625u);
    for (const map::PriorityPoint& p : out) EXPECT_NEAR(p.p_W.z(), 1.0, 0.05);
  }
  perception::PriorityCloudFilterConfig bad;
  bad.voxel_leaf_m = -1.0;
  EXPECT_THROW(perception::filterPriorityCloud(cloud, bad), Error);
}

}  // namespace
}  // namespace stem
