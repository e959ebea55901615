#include "stem/gain/object_finder.h"

#include <gtest/gtest.h>

#include <limits>
#include <string>
#include <vector>

#include "gain_test_util.h"
#include "stem/core/error.h"
#include "stem/map/occupancy_grid.h"
#include "stem/map/priority_grid.h"

namespace stem::gain {
namespace {

const AlignedBox kMap{Vec3(0, 0, 0), Vec3(2.0, 2.0, 1.0)};  // 20 x 20 x 10 voxels at 0.1 m

struct Maps {
  map::OccupancyGrid occupancy{map::OccupancyConfig{}, kMap, kMap};
  map::PriorityGrid priorities{map::PriorityConfig{}, occupancy.geometry()};

  /// Marks voxel i occupied with priority p.
  void object(const Index3& i, float p) {
    occupancy.setState(i, map::VoxelState::kOccupied);
    priorities.setPriority(i, p);
  }
  /// Fills [lo, hi) (indices) with occupied voxels of priority p.
  void block(const Index3& lo, const Index3& hi, float p) {
    for (int x = lo.x(); x < hi.x(); ++x)
      for (int y = lo.y(); y < hi.y(); ++y)
        for (int z = lo.z(); z < hi.z(); ++z) object(Index3(x, y, z), p);
  }
  IndexBox all() const { return occupancy.geometry().indexBounds(); }
};

using test::expectErrorNaming;

void expectBox(const AlignedBox& box, const Vec3& min, const Vec3& max) {
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(box.min[a], min[a], 1e-12) << "axis " << a;
    EXPECT_NEAR(box.max[a], max[a], 1e-12) << "axis " << a;
  }
}

TEST(ObjectFinderConfig, DefaultsAreTheOriginalStemValues) {
  const ObjectFinderConfig c;
  EXPECT_DOUBLE_EQ(c.min_priority, 1.0);
  EXPECT_DOUBLE_EQ(c.cluster_tolerance_m, 0.15);
  EXPECT_DOUBLE_EQ(c.max_priority_difference, 0.1);
  EXPECT_EQ(c.min_cluster_size, 5);
  EXPECT_EQ(c.max_cluster_size, 100);
  EXPECT_DOUBLE_EQ(c.box_padding_m, 0.02);
  EXPECT_DOUBLE_EQ(c.local_overlap_threshold, 0.5);
  EXPECT_DOUBLE_EQ(c.global_overlap_threshold, 0.5);
  EXPECT_DOUBLE_EQ(c.max_merge_priority_difference, 0.8);
  EXPECT_NO_THROW(c.validate());
}

TEST(ObjectFinderConfig, RejectsBadValuesNamingTheField) {
  const auto bad = [](auto mutate, const std::string& field) {
    ObjectFinderConfig c;
    mutate(c);
    expectErrorNaming([&] { c.validate(); }, "ObjectFinderConfig." + field);
    expectErrorNaming([&] { ObjectFinder f(c); }, "ObjectFinderConfig." + field);
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  bad([](auto& c) { c.min_priority = 0.5; }, "min_priority");
  bad([&](auto& c) { c.min_priority = nan; }, "min_priority");
  bad([](auto& c) { c.cluster_tolerance_m = 0.0; }, "cluster_tolerance_m");
  bad([&](auto& c) { c.max_priority_difference = nan; }, "max_priority_difference");
  bad([](auto& c) { c.min_cluster_size = 0; }, "min_cluster_size");
  bad([](auto& c) { c.max_cluster_size = 4; }, "max_cluster_size");
  bad([](auto& c) { c.box_padding_m = 0.0; }, "box_padding_m");
  bad([](auto& c) { c.local_overlap_threshold = 1.0; }, "local_overlap_threshold");
  bad([](auto& c) { c.global_overlap_threshold = -0.1; }, "global_overlap_threshold");
  bad([](auto& c) { c.max_merge_priority_difference = -1.0; }, "max_merge_priority_difference");
}

TEST(ObjectFinder, OneBlockGivesOnePaddedBoxWithTheMeanPriority) {
  Maps m;
  m.block(Index3(5, 5, 3), Index3(7, 7, 5), 5.0f);  // 8 voxels, centres 0.55 .. 0.65
  m.priorities.setPriority(Index3(6, 6, 4), 6.0f);
  ObjectFinder finder;
  // The voxel with priority 6 is not linked to its neighbours (|dp| = 1 > 0.1): a cluster of 7
  // and a single voxel (too small).
  std::vector<SemanticObject> found = finder.detect(m.priorities, m.occupancy, m.all());
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].voxels, 7);
  EXPECT_DOUBLE_EQ(found[0].priority, 5.0);
  expectBox(found[0].box_W, Vec3(0.53, 0.53, 0.33), Vec3(0.67, 0.67, 0.47));
  EXPECT_EQ(found[0].id, -1);

  m.priorities.setPriority(Index3(6, 6, 4), 5.08f);  // now linked (|dp| <= 0.1)
  found = finder.detect(m.priorities, m.occupancy, m.all());
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].voxels, 8);
  EXPECT_NEAR(found[0].priority, (7 * 5.0 + 5.08) / 8.0, 1e-6);
  const auto corners = found[0].corners_W();
  EXPECT_TRUE(corners[0].isApprox(Vec3(0.53, 0.53, 0.33)));
  EXPECT_TRUE(corners[7].isApprox(Vec3(0.67, 0.67, 0.47)));
  EXPECT_TRUE(corners[1].isApprox(Vec3(0.67, 0.53, 0.33)));
  EXPECT_TRUE(found[0].centroid_W().isApprox(Vec3(0.6, 0.6, 0.4)));
}

TEST(ObjectFinder, ClusterSizeLimitsDiscardSmallAndLargeClusters) {
  Maps m;
  m.block(Index3(1, 1, 1), Index3(3, 3, 2), 4.0f);    // 4 voxels: too small
  m.block(Index3(10, 1, 1), Index3(15, 6, 6), 4.0f);  // 125 voxels: too large
  m.block(Index3(1, 10, 1), Index3(6, 11, 2), 4.0f);  // 5 voxels: kept
  ObjectFinderStats stats;
  const ObjectFinder finder;
  const auto found = finder.detect(m.priorities, m.occupancy, m.all(), &stats);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].voxels, 5);
  EXPECT_EQ(stats.points, 4 + 125 + 5);
  EXPECT_EQ(stats.clusters, 3);
  EXPECT_EQ(stats.clusters_too_small, 1);
  EXPECT_EQ(stats.clusters_too_large, 1);
  EXPECT_EQ(stats.objects_detected, 1);
}

TEST(ObjectFinder, LinksAreFaceAndEdgeNeighboursAtTheOriginalTolerance) {
  // 0.15 m at 0.1 m voxels: face (0.1) and edge (0.141) neighbours link, corners (0.173) and
  // gaps of one voxel (0.2) do not.
  Maps m;
  ObjectFinderConfig c;
  c.min_cluster_size = 1;
  const ObjectFinder finder(c);
  m.object(Index3(2, 2, 2), 3.0f);
  m.object(Index3(3, 3, 2), 3.0f);  // edge diagonal of the first
  m.object(Index3(4, 4, 3), 3.0f);  // corner diagonal of the second
  m.object(Index3(6, 4, 3), 3.0f);  // one-voxel gap from the third
  const auto found = finder.detect(m.priorities, m.occupancy, m.all());
  ASSERT_EQ(found.size(), 3u);
  EXPECT_EQ(found[0].voxels, 2);
  EXPECT_EQ(found[1].voxels, 1);
  EXPECT_EQ(found[2].voxels, 1);
  // Order: by the lowest voxel address of each cluster (x-major).
  EXPECT_LT(found[0].box_W.min.x(), found[1].box_W.min.x());
  EXPECT_LT(found[1].box_W.min.x(), found[2].box_W.min.x());
  // A larger tolerance (0.21 m) links the corner diagonal and the 0.2 m gap too.
  c.cluster_tolerance_m = 0.21;
  const auto wider = ObjectFinder(c).detect(m.priorities, m.occupancy, m.all());
  ASSERT_EQ(wider.size(), 1u);
  EXPECT_EQ(wider[0].voxels, 4);
}

TEST(ObjectFinder, PriorityConditionSplitsStepsButFollowsGradualChains) {
  Maps m;
  for (int x = 0; x < 5; ++x) m.object(Index3(2 + x, 5, 5), 5.0f);
  for (int x = 5; x < 10; ++x) m.object(Index3(2 + x, 5, 5), 5.5f);
  const ObjectFinder finder;
  auto found = finder.detect(m.priorities, m.occupancy, m.all());
  ASSERT_EQ(found.size(), 2u);
  EXPECT_DOUBLE_EQ(found[0].priority, 5.0);
  EXPECT_DOUBLE_EQ(found[1].priority, 5.5);
  // Steps of 0.05 per voxel: every link satisfies |dp| <= 0.1, so one cluster of 10.
  for (int x = 0; x < 10; ++x) m.priorities.setPriority(Index3(2 + x, 5, 5), 5.0f + 0.05f * x);
  found = finder.detect(m.priorities, m.occupancy, m.all());
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].voxels, 10);
  EXPECT_NEAR(found[0].priority, 5.225, 1e-5);
  expectBox(found[0].box_W, Vec3(0.23, 0.53, 0.53), Vec3(1.17, 0.57, 0.57));
}

TEST(ObjectFinder, OnlyOccupiedVoxelsAtOrAboveMinPriorityInsideTheBoxCount) {
  Maps m;
  m.block(Index3(2, 2, 2), Index3(7, 3, 3), 2.0f);
  // Free voxels with a (stale) priority do not count.
  for (int x = 2; x < 7; ++x) m.priorities.setPriority(Index3(x, 12, 2), 2.0f);
  ObjectFinderConfig c;
  EXPECT_EQ(ObjectFinder(c).detect(m.priorities, m.occupancy, m.all()).size(), 1u);
  c.min_priority = 2.5;
  EXPECT_TRUE(ObjectFinder(c).detect(m.priorities, m.occupancy, m.all()).empty());
  c.min_priority = 2.0;
  EXPECT_EQ(ObjectFinder(c).detect(m.priorities, m.occupancy, m.all()).size(), 1u);
  // A local box that cuts the line leaves 3 voxels (too small); boxes beyond the map are clipped.
  const ObjectFinder finder(c);
  EXPECT_TRUE(finder.detect(m.priorities, m.occupancy, IndexBox{Index3(0, 0, 0), Index3(5, 20, 10)})
                  .empty());
  EXPECT_EQ(finder
                .detect(m.priorities, m.occupancy,
                        IndexBox{Index3(-100, -100, -100), Index3(100, 100, 100)})
                .size(),
            1u);
  EXPECT_TRUE(finder.detect(m.priorities, m.occupancy, IndexBox{}).empty());
}

TEST(ObjectFinder, OverlapRatiosAndSimilarity) {
  const AlignedBox a{Vec3(0, 0, 0), Vec3(1, 1, 1)};
  OverlapRatios r = overlapRatios(a, AlignedBox{Vec3(0.5, 0, 0), Vec3(1.5, 1, 1)});
  EXPECT_DOUBLE_EQ(r.of_a, 0.5);
  EXPECT_DOUBLE_EQ(r.of_b, 0.5);
  r = overlapRatios(a, AlignedBox{Vec3(0.25, 0.25, 0.25), Vec3(0.75, 0.75, 0.75)});
  EXPECT_DOUBLE_EQ(r.of_a, 0.125);
  EXPECT_DOUBLE_EQ(r.of_b, 1.0);
  r = overlapRatios(a, AlignedBox{Vec3(1, 0, 0), Vec3(2, 1, 1)});  // touching: no volume
  EXPECT_EQ(r.of_a, 0.0);
  EXPECT_EQ(r.of_b, 0.0);

  SemanticObject x{0, a, 5.0, 8};
  SemanticObject y{1, AlignedBox{Vec3(0.5, 0, 0), Vec3(1.5, 1, 1)}, 5.0, 8};
  EXPECT_FALSE(objectsSimilar(x, y, 0.5, 0.8));  // exactly 0.5 is not > 0.5
  y.box_W.min.x() = 0.4;
  y.box_W.max.x() = 1.4;
  EXPECT_TRUE(objectsSimilar(x, y, 0.5, 0.8));
  y.priority = 5.8;
  EXPECT_TRUE(objectsSimilar(x, y, 0.5, 0.8));
  y.priority = 5.9;
  EXPECT_FALSE(objectsSimilar(x, y, 0.5, 0.8));
  // A small box inside a large one is similar whatever the large one's volume.
  SemanticObject small{2, AlignedBox{Vec3(0.1, 0.1, 0.1), Vec3(0.2, 0.2, 0.2)}, 5.0, 1};
  EXPECT_TRUE(objectsSimilar(x, small, 0.5, 0.8));
}

TEST(ObjectFinder, FusesRepeatedDetectionsIntoOnePersistentObject) {
  Maps m;
  m.block(Index3(5, 5, 3), Index3(7, 7, 5), 5.0f);
  ObjectFinder finder;
  auto objects = finder.update(m.priorities, m.occupancy, m.all());
  ASSERT_EQ(objects.size(), 1u);
  EXPECT_EQ(objects[0].id, 0);
  EXPECT_EQ(finder.lastStats().appended, 1);
  objects = finder.update(m.priorities, m.occupancy, m.all());
  ASSERT_EQ(objects.size(), 1u);
  EXPECT_EQ(objects[0].id, 0);
  EXPECT_EQ(finder.lastStats().merged_into_existing, 1);
  EXPECT_DOUBLE_EQ(objects[0].priority, 5.0);
  EXPECT_EQ(objects[0].voxels, 16);  // sum over the merges

  // Priority 5.6 (|dp| 0.6 <= 0.8): merged, priority = mean of the two.
  m.block(Index3(5, 5, 3), Index3(7, 7, 5), 5.6f);
  objects = finder.update(m.priorities, m.occupancy, m.all());
  ASSERT_EQ(objects.size(), 1u);
  EXPECT_NEAR(objects[0].priority, 5.3, 1e-6);
  // Priority 7 (|dp| 1.7): a new object with the same box.
  m.block(Index3(5, 5, 3), Index3(7, 7, 5), 7.0f);
  objects = finder.update(m.priorities, m.occupancy, m.all());
  ASSERT_EQ(objects.size(), 2u);
  EXPECT_EQ(objects[1].id, 1);
  EXPECT_DOUBLE_EQ(objects[1].priority, 7.0);

  // Objects persist when their voxels leave the local box or become free.
  objects = finder.update(m.priorities, m.occupancy, IndexBox{});
  EXPECT_EQ(objects.size(), 2u);
  finder.clear();
  EXPECT_TRUE(finder.objects().empty());
  objects = finder.update(m.priorities, m.occupancy, m.all());
  ASSERT_EQ(objects.size(), 1u);
  EXPECT_EQ(objects[0].id, 2);  // ids are never reused
}

TEST(ObjectFinder, ShiftedDetectionGrowsTheObjectByUnion) {
  Maps m;
  m.block(Index3(5, 5, 3), Index3(10, 6, 4), 4.0f);  // x 0.55 .. 0.95
  ObjectFinder finder;
  finder.update(m.priorities, m.occupancy, m.all());
  // The same line shifted by one voxel: overlap 4/5 of each box's length -> merged by union.
  m.occupancy.setState(Index3(5, 5, 3), map::VoxelState::kFree);
  m.object(Index3(10, 5, 3), 4.0f);
  const auto& objects = finder.update(m.priorities, m.occupancy, m.all());
  ASSERT_EQ(objects.size(), 1u);
  expectBox(objects[0].box_W, Vec3(0.53, 0.53, 0.33), Vec3(1.07, 0.57, 0.37));
}

TEST(ObjectFinder, PairwiseGlobalMergeAbsorbsObjectsBridgedByAGrownBox) {
  Maps m;
  m.block(Index3(2, 5, 5), Index3(7, 6, 6), 4.0f);    // A: x 0.25 .. 0.65
  m.block(Index3(10, 5, 5), Index3(15, 6, 6), 4.0f);  // B: x 1.05 .. 1.45
  ObjectFinder finder;
  auto objects = finder.update(m.priorities, m.occupancy, m.all());
  ASSERT_EQ(objects.size(), 2u);
  // Bridge the gap: one 13-voxel line whose box contains both -> merged into A (the first similar
  // one), then A's grown box contains B, which the global pass absorbs.
  m.block(Index3(7, 5, 5), Index3(10, 6, 6), 4.0f);
  objects = finder.update(m.priorities, m.occupancy, m.all());
  ASSERT_EQ(objects.size(), 1u);
  EXPECT_EQ(objects[0].id, 0);
  EXPECT_EQ(finder.lastStats().merged_into_existing, 1);
  EXPECT_EQ(finder.lastStats().merged_globally, 1);
  expectBox(objects[0].box_W, Vec3(0.23, 0.53, 0.53), Vec3(1.47, 0.57, 0.57));
  EXPECT_EQ(objects[0].voxels, 5 + 5 + 13);
}

TEST(ObjectFinder, IsDeterministic) {
  Maps m;
  for (int k = 0; k < 6; ++k) {
    m.block(Index3(1 + 3 * k, 2 + (k % 3), 1), Index3(3 + 3 * k, 5 + (k % 3), 3),
            static_cast<float>(1 + k));
  }
  ObjectFinder a;
  ObjectFinder b;
  const auto oa = a.update(m.priorities, m.occupancy, m.all());
  const auto ob = b.update(m.priorities, m.occupancy, m.all());
  ASSERT_EQ(oa.size(), 6u);
  ASSERT_EQ(oa.size(), ob.size());
  for (std::size_t k = 0; k < oa.size(); ++k) {
    EXPECT_EQ(oa[k].id, ob[k].id);
    EXPECT_EQ(oa[k].box_W.min, ob[k].box_W.min);
    EXPECT_EQ(oa[k].box_W.max, ob[k].box_W.max);
    EXPECT_EQ(oa[k].priority, ob[k].priority);
    EXPECT_DOUBLE_EQ(oa[k].priority, 1.0 + static_cast<double>(k));
  }
}

TEST(ObjectFinder, RejectsGridsOfDifferentGeometry) {
  Maps m;
  const map::PriorityGrid other(map::PriorityConfig{},
                                GridGeometry(AlignedBox{Vec3(0, 0, 0), Vec3(1, 1, 1)}, 0.1));
  ObjectFinder finder;
  expectErrorNaming([&] { finder.update(other, m.occupancy, m.all()); }, "share their geometry");
  expectErrorNaming([&] { finder.detect(other, m.occupancy, m.all()); }, "share their geometry");
}

}  // namespace
}  // namespace stem::gain
