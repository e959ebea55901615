#pragma once
// PNG plots of a bench (PLplot, pngcairo, like topdown.png of `stem run`):
//  * trajectories.png: one panel per scene (rows) and method (columns), the top-down map and the
//    flown trajectory of trial 0, like the paper's qualitative figures;
//  * time_to_target.png: per scene, the fraction of trials that found the target by time t (an
//    empirical CDF of t*; it ends at the success rate, failures never reach the curve);
//  * explored_volume.png: per scene, the known volume over time [m^3], mean over the trials of
//    each method (an episode that ended keeps its final volume).

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "topdown_plot.h"

namespace stem::app::bench {

struct PlotMethod {
  std::string method;
  int episodes = 0;
  std::vector<double> time_to_target_s;                             ///< of the successful episodes
  std::vector<std::vector<std::pair<double, double>>> explored_m3;  ///< per episode (t_s, m^3)
  std::optional<TopdownData> topdown;                               ///< trial 0, when finished
};

struct PlotScene {
  std::string scene;
  double time_limit_s = 300.0;
  std::vector<PlotMethod> methods;
};

/// Each throws stem::Error naming the file when it cannot be written.
void writeTrajectoriesPng(const std::vector<PlotScene>& scenes, const std::string& path);
void writeTimeToTargetPng(const std::vector<PlotScene>& scenes, const std::string& path);
void writeExploredVolumePng(const std::vector<PlotScene>& scenes, const std::string& path);

}  // namespace stem::app::bench
