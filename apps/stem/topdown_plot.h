#pragma once
// Top-down PNG of a mission (PLplot, pngcairo device): the final map seen from above (obstacles,
// free and unknown space), frontier cells, semantic objects coloured by priority, the trajectory
// coloured by time, the start and the target. Light background, printable colours, and an in-figure
// key so the image reads without a legend file.

#include <string>
#include <vector>

#include "stem/core/grid.h"

namespace stem::app {

struct TopdownData {
  std::string title;
  /// Metric extent of the cell grid in W (x, y).
  double x_min = 0, x_max = 1, y_min = 0, y_max = 1;
  int nx = 0, ny = 0;
  /// Per cell (row-major, x fastest): 0 unknown, 1 free, 2 occupied.
  std::vector<unsigned char> cells;
  struct Point {
    double x = 0, y = 0;
  };
  std::vector<Point> frontiers;
  /// Semantic observations: position and priority in [1, p_max].
  struct PriorityPoint {
    double x = 0, y = 0;
    int priority = 1;
  };
  std::vector<PriorityPoint> priorities;
  int p_max = 8;
  /// Trajectory samples (x, y, t [s]).
  struct TrajectoryPoint {
    double x = 0, y = 0, t = 0;
  };
  std::vector<TrajectoryPoint> trajectory;
  Point start;
  std::vector<Point> targets;
  bool target_found = false;
};

/// Writes `data` as a PNG to `path`; throws stem::Error when the file cannot be written.
void writeTopdownPng(const TopdownData& data, const std::string& path, int width_px = 1100);

}  // namespace stem::app
