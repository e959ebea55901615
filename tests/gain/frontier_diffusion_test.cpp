#include "stem/gain/frontier_diffusion.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "stem/core/error.h"
#include "stem/core/random.h"
#include "stem/map/priority_grid.h"

namespace stem::gain {
namespace {

const AlignedBox kMap{Vec3(0, 0, 0), Vec3(2.0, 1.6, 1.2)};  // 20 x 16 x 12 voxels at 0.1 m

/// The obvious partial convolution, written independently of the implementation: every offset of
/// the window, explicit Gaussian, only observed voxels inside the map count.
double bruteForce(const map::PriorityGrid& grid, const Index3& f, double sigma, int window,
                  double p_max) {
  const int h = window / 2;
  double num = 0.0;
  double den = 0.0;
  for (int dx = -h; dx <= h; ++dx) {
    for (int dy = -h; dy <= h; ++dy) {
      for (int dz = -h; dz <= h; ++dz) {
        const Index3 n = f + Index3(dx, dy, dz);
        if (!grid.geometry().contains(n)) continue;
        const float p = grid.priority(n);
        if (p == map::PriorityGrid::kNoPriority) continue;
        const double w = std::exp(-(dx * dx + dy * dy + dz * dz) / (2.0 * sigma * sigma));
        num += w * p;
        den += w;
      }
    }
  }
  if (den == 0.0) return 1.0;
  return std::min(std::max(num / den, 1.0), p_max);
}

map::PriorityGrid randomSparseGrid(const GridGeometry& g, Random& rng, double density) {
  map::PriorityConfig pc;
  map::PriorityGrid grid(pc, g);
  for (int x = 0; x < g.dims().x(); ++x) {
    for (int y = 0; y < g.dims().y(); ++y) {
      for (int z = 0; z < g.dims().z(); ++z) {
        if (!rng.bernoulli(density)) continue;
        // Integer and non-integer priorities (the EMA produces both).
        const double p =
            rng.bernoulli(0.5) ? static_cast<double>(rng.uniformInt(1, 8)) : rng.uniform(1.0, 8.0);
        grid.setPriority(Index3(x, y, z), static_cast<float>(p));
      }
    }
  }
  return grid;
}

TEST(DiffusionConfig, DefaultsAreThePapersTable) {
  const DiffusionConfig c;
  EXPECT_DOUBLE_EQ(c.sigma_voxels, 2.0);
  EXPECT_EQ(c.window, 5);
  EXPECT_DOUBLE_EQ(c.p_max, 8.0);
  EXPECT_NO_THROW(c.validate());
}

TEST(DiffusionConfig, RejectsBadValuesNamingTheField) {
  auto expectError = [](DiffusionConfig c, const std::string& field) {
    try {
      c.validate();
      ADD_FAILURE() << "no error for " << field;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("DiffusionConfig." + field), std::string::npos)
          << e.what();
    }
  };
  DiffusionConfig c;
  c.sigma_voxels = 0.0;
  expectError(c, "sigma_voxels");
  c.sigma_voxels = -1.0;
  expectError(c, "sigma_voxels");
  c.sigma_voxels = std::numeric_limits<double>::quiet_NaN();
  expectError(c, "sigma_voxels");
  c = {};
  c.window = 4;
  expectError(c, "window");
  c.window = 0;
  expectError(c, "window");
  c.window = -3;
  expectError(c, "window");
  c.window = 33;
  expectError(c, "window");
  c = {};
  c.p_max = 0.5;
  expectError(c, "p_max");
  c = {};
  c.local_half_extent_m = Vec3(1, -1, 1);
  expectError(c, "local_half_extent_m");
  c = {};
  c.change_tolerance = -1e-3;
  expectError(c, "change_tolerance");
  const GridGeometry g(kMap, 0.1);
  DiffusionConfig bad;
  bad.window = 2;
  EXPECT_THROW(FrontierDiffusion(bad, g), Error);
}

TEST(FrontierDiffusion, PartialConvolutionEqualsBruteForceOnRandomSparseGrids) {
  const GridGeometry g(kMap, 0.1);
  Random rng(42);
  struct Case {
    double sigma;
    int window;
    double density;
  };
  for (const Case& c : {Case{2.0, 5, 0.02}, Case{2.0, 5, 0.2}, Case{0.7, 3, 0.05},
                        Case{3.5, 7, 0.01}, Case{1.0, 1, 0.3}}) {
    const map::PriorityGrid grid = randomSparseGrid(g, rng, c.density);
    DiffusionConfig dc;
    dc.sigma_voxels = c.sigma;
    dc.window = c.window;
    dc.change_tolerance = 0.0;
    FrontierDiffusion diffusion(dc, g);
    // Every voxel of the map (interior and border) as "frontier".
    std::vector<VoxelAddress> all;
    for (VoxelAddress a = 0; a < g.numVoxels(); ++a) all.push_back(a);
    diffusion.diffuse(grid, all);
    int with_input = 0;
    for (VoxelAddress a = 0; a < g.numVoxels(); ++a) {
      const Index3 i = g.addressToIndex(a);
      const double expected = bruteForce(grid, i, c.sigma, c.window, 8.0);
      ASSERT_NEAR(diffusion.convolve(grid, i), expected, 1e-9) << i.transpose();
      ASSERT_NEAR(diffusion.value(a), expected, 1e-5) << i.transpose();  // stored as float
      if (expected != 1.0) ++with_input;
    }
    EXPECT_GT(with_input, 0);  // the case is not trivial
  }
}

TEST(FrontierDiffusion, ValueInRangeAndOneFarFromAnyPriority) {
  const GridGeometry g(kMap, 0.1);
  map::PriorityGrid grid({}, g);
  // An object of priority 8 in one corner, low priorities next to it.
  for (int x = 0; x < 3; ++x) grid.setPriority(Index3(x, 0, 0), 8.0f);
  grid.setPriority(Index3(0, 1, 0), 1.0f);
  FrontierDiffusion diffusion({}, g);
  std::vector<VoxelAddress> all;
  for (VoxelAddress a = 0; a < g.numVoxels(); ++a) all.push_back(a);
  diffusion.diffuse(grid, all);
  bool saw_high = false;
  for (VoxelAddress a = 0; a < g.numVoxels(); ++a) {
    const double d = diffusion.value(a);
    EXPECT_GE(d, 1.0);
    EXPECT_LE(d, 8.0);
    const Index3 i = g.addressToIndex(a);
    if ((i.array() > Index3(2 + 2, 1 + 2, 0 + 2).array()).any()) {
      EXPECT_EQ(d, 1.0) << i.transpose();  // no observed voxel in the 5^3 window
    }
    saw_high = saw_high || d > 7.0;
  }
  EXPECT_TRUE(saw_high);
  EXPECT_EQ(diffusion.lastStats().voxels_processed, g.numVoxels());
  // A window containing only p_max voxels gives exactly p_max.
  EXPECT_NEAR(diffusion.convolve(grid, Index3(4, 0, 0)), 8.0, 1e-12);
}

TEST(FrontierDiffusion, UnprocessedVoxelsReadOneAndOutsideVoxelsKeepTheirValue) {
  const GridGeometry g(kMap, 0.1);
  map::PriorityGrid grid({}, g);
  grid.setPriority(Index3(5, 5, 5), 6.0f);
  FrontierDiffusion diffusion({}, g);
  const VoxelAddress a = g.indexToAddress(Index3(5, 5, 6));
  const VoxelAddress b = g.indexToAddress(Index3(6, 5, 5));
  EXPECT_EQ(diffusion.value(a), 1.0);
  std::vector<VoxelAddress> changed;
  const std::vector<VoxelAddress> first{a, b};
  diffusion.diffuse(grid, first, &changed);
  EXPECT_EQ(changed, first);
  EXPECT_NEAR(diffusion.value(a), 6.0, 1e-6);
  // The priority changes; only `a` is re-processed (b is "outside the local region").
  grid.setPriority(Index3(5, 5, 5), 2.0f);
  changed.clear();
  const std::vector<VoxelAddress> second{a};
  diffusion.diffuse(grid, second, &changed);
  EXPECT_EQ(changed, second);
  EXPECT_NEAR(diffusion.value(a), 2.0, 1e-6);
  EXPECT_NEAR(diffusion.value(b), 6.0, 1e-6);
  // Nothing changes: nothing reported.
  changed.clear();
  diffusion.diffuse(grid, second, &changed);
  EXPECT_TRUE(changed.empty());
  EXPECT_EQ(diffusion.lastStats().voxels_changed, 0);
  diffusion.reset(b);
  EXPECT_EQ(diffusion.value(b), 1.0);
}

TEST(FrontierDiffusion, ChangeToleranceKeepsStoredValueWithinTolerance) {
  const GridGeometry g(kMap, 0.1);
  map::PriorityGrid grid({}, g);
  grid.setPriority(Index3(5, 5, 5), 4.0f);
  DiffusionConfig dc;
  dc.change_tolerance = 0.01;
  FrontierDiffusion diffusion(dc, g);
  const std::vector<VoxelAddress> v{g.indexToAddress(Index3(5, 5, 6))};
  std::vector<VoxelAddress> changed;
  diffusion.diffuse(grid, v, &changed);
  EXPECT_EQ(changed.size(), 1u);
  grid.setPriority(Index3(5, 5, 5), 4.005f);  // below tolerance: not stored, not reported
  changed.clear();
  diffusion.diffuse(grid, v, &changed);
  EXPECT_TRUE(changed.empty());
  EXPECT_NEAR(diffusion.value(v[0]), 4.0, 1e-6);
  grid.setPriority(Index3(5, 5, 5), 4.02f);
  diffusion.diffuse(grid, v, &changed);
  EXPECT_EQ(changed.size(), 1u);
  EXPECT_NEAR(diffusion.value(v[0]), 4.02, 1e-6);
}

TEST(FrontierDiffusion, BadInputThrows) {
  const GridGeometry g(kMap, 0.1);
  map::PriorityGrid grid({}, g);
  FrontierDiffusion diffusion({}, g);
  const std::vector<VoxelAddress> bad{-1};
  EXPECT_THROW(diffusion.diffuse(grid, bad), Error);
  const std::vector<VoxelAddress> bad2{g.numVoxels()};
  EXPECT_THROW(diffusion.diffuse(grid, bad2), Error);
  const GridGeometry other(AlignedBox{Vec3(0, 0, 0), Vec3(1, 1, 1)}, 0.1);
  map::PriorityGrid other_grid({}, other);
  const std::vector<VoxelAddress> ok{0};
  EXPECT_THROW(diffusion.diffuse(other_grid, ok), Error);
  EXPECT_THROW(diffusion.reset(-5), Error);
  EXPECT_THROW(diffusion.localBox(Vec3(std::nan(""), 0, 0)), Error);
}

TEST(FrontierDiffusion, LocalBoxCoversTheHalfExtentClippedToTheMap) {
  const GridGeometry g(kMap, 0.1);
  DiffusionConfig dc;
  dc.local_half_extent_m = Vec3(0.5, 0.3, 10.0);
  FrontierDiffusion diffusion(dc, g);
  const IndexBox box = diffusion.localBox(Vec3(1.05, 0.85, 0.55));
  EXPECT_EQ(box.min, Index3(5, 5, 0));
  EXPECT_EQ(box.max, Index3(16, 12, 12));
}

TEST(DiffusionMode, NamesRoundTripAndBadNamesThrow) {
  for (DiffusionMode m : {DiffusionMode::kPaper, DiffusionMode::kStemOriginal}) {
    EXPECT_EQ(parseDiffusionMode(toString(m)), m);
  }
  try {
    parseDiffusionMode("fuel");
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("DiffusionConfig.mode"), std::string::npos) << e.what();
  }
  EXPECT_EQ(DiffusionConfig{}.mode, DiffusionMode::kPaper);
}

/// A line of frontier voxels x = 1..9 at (y, z) = (5, 5) with one priority-8 voxel at x = 0.
struct Line {
  GridGeometry g{kMap, 0.1};
  map::PriorityGrid grid{map::PriorityConfig{}, g};
  std::vector<VoxelAddress> frontier;
  Line() {
    grid.setPriority(Index3(0, 5, 5), 8.0f);
    for (int x = 1; x <= 9; ++x) frontier.push_back(g.indexToAddress(Index3(x, 5, 5)));
  }
};

TEST(FrontierDiffusion, PaperModeDoesNotPropagateAlongFrontiers) {
  Line l;
  FrontierDiffusion diffusion({}, l.g);
  for (int call = 0; call < 5; ++call) diffusion.diffuse(l.grid, l.frontier);
  EXPECT_NEAR(diffusion.value(l.frontier[0]), 8.0, 1e-6);  // x = 1, 2 see the object
  EXPECT_NEAR(diffusion.value(l.frontier[1]), 8.0, 1e-6);
  for (std::size_t k = 2; k < l.frontier.size(); ++k)
    EXPECT_EQ(diffusion.value(l.frontier[k]), 1.0);
}

TEST(FrontierDiffusion, StemOriginalModeFeedsFrontiersIntoEachOther) {
  Line l;
  DiffusionConfig dc;
  dc.mode = DiffusionMode::kStemOriginal;
  dc.change_tolerance = 0.0;
  FrontierDiffusion diffusion(dc, l.g);
  // Passed in reverse: the rule still processes ascending addresses (raster order, in place).
  std::vector<VoxelAddress> reversed(l.frontier.rbegin(), l.frontier.rend());
  diffusion.diffuse(l.grid, reversed);
  // x = 1: the only valid input is the object (the centre and x = 2, 3 are still 0): 0.9 * 8.
  EXPECT_NEAR(diffusion.value(l.frontier[0]), 7.2, 1e-5);
  // x = 2: the object at offset -2 and the already updated x = 1 at offset -1.
  const double w2 = std::exp(-4.0 / 8.0);
  const double w1 = std::exp(-1.0 / 8.0);
  EXPECT_NEAR(diffusion.value(l.frontier[1]), 0.9 * (8.0 * w2 + 7.2 * w1) / (w2 + w1), 1e-5);
  // In one pass the priority travels along the whole line (beyond the 5-voxel window).
  EXPECT_GT(diffusion.value(l.frontier[8]), 1.0);
  // Temporal smoothing of a frontier voxel without input: 0.9, 0.99, 0.999 (below 1).
  const std::vector<VoxelAddress> lonely{l.g.indexToAddress(Index3(15, 12, 8))};
  for (double expected : {0.9, 0.99, 0.999}) {
    diffusion.diffuse(l.grid, lonely);
    EXPECT_NEAR(diffusion.value(lonely[0]), expected, 1e-6);
  }
}

}  // namespace
}  // namespace stem::gain
