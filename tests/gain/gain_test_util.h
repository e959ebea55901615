#pragma once
// Shared helpers of the gain tests.

#include <gtest/gtest.h>

#include <string>

#include "stem/core/error.h"
#include "stem/map/occupancy_grid.h"

namespace stem::gain::test {

/// Expects f() to throw a stem::Error whose message contains `text`.
template <typename F>
void expectErrorNaming(F&& f, const std::string& text) {
  try {
    f();
    ADD_FAILURE() << "no stem::Error mentioning " << text;
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
  }
}

/// Sets every voxel of the half-open index box [lo, hi) to `state`.
inline void fill(map::OccupancyGrid& grid, const Index3& lo, const Index3& hi,
                 map::VoxelState state) {
  for (int x = lo.x(); x < hi.x(); ++x)
    for (int y = lo.y(); y < hi.y(); ++y)
      for (int z = lo.z(); z < hi.z(); ++z) grid.setState(Index3(x, y, z), state);
}

}  // namespace stem::gain::test
