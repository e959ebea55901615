#include "stem/route/local_refinement.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "stem/core/error.h"

namespace stem::route {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

void checkInput(const RefinementStart& start, std::span<const RefinementCluster> tour) {
  if (!start.position_W.allFinite() || !std::isfinite(start.yaw_rad) ||
      !start.velocity_W.allFinite()) {
    fail("refineLocalTour: non-finite start state (position ", start.position_W.transpose(),
         ", yaw ", start.yaw_rad, ", velocity ", start.velocity_W.transpose(), ")");
  }
  if (tour.empty()) fail("refineLocalTour: the tour has no cluster");
  for (std::size_t c = 0; c < tour.size(); ++c) {
    const auto& vps = tour[c].viewpoints;
    if (vps.empty()) fail("refineLocalTour: tour cluster ", c, " has no viewpoint");
    for (std::size_t v = 0; v < vps.size(); ++v) {
      const RefinementViewpoint& p = vps[v];
      if (!p.position_W.allFinite() || !std::isfinite(p.yaw_rad) || !std::isfinite(p.gain) ||
          p.gain < 0.0) {
        fail("refineLocalTour: tour cluster ", c, " viewpoint ", v,
             " has a non-finite position or yaw, or a gain that is not finite and >= 0 (gain ",
             p.gain, ")");
      }
    }
  }
}

/// Viewpoint indices by gain descending, ties in input order.
std::vector<int> byGain(const RefinementCluster& cluster) {
  std::vector<int> order(cluster.viewpoints.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return cluster.viewpoints[static_cast<std::size_t>(a)].gain >
           cluster.viewpoints[static_cast<std::size_t>(b)].gain;
  });
  return order;
}

/// Step 2 (FUEL's getViewpointsInfo) on the gain-sorted order.
std::vector<int> candidatesOf(const RefinementCluster& cluster, const std::vector<int>& order,
                              const Vec3& start_W, const LocalRefinementConfig& config) {
  const double threshold =
      config.max_decay * cluster.viewpoints[static_cast<std::size_t>(order.front())].gain;
  for (const bool distance_filter : {true, false}) {
    std::vector<int> out;
    for (std::size_t k = 0; k < order.size(); ++k) {
      const RefinementViewpoint& v = cluster.viewpoints[static_cast<std::size_t>(order[k])];
      if (k > 0 && v.gain <= threshold) break;
      if (distance_filter && (v.position_W - start_W).norm() < config.min_distance_m) continue;
      out.push_back(order[k]);
      if (static_cast<int>(out.size()) >= config.max_viewpoints) break;
    }
    if (!out.empty()) return out;
  }
  return {order.front()};  // unreachable: the pass without the filter always takes the best
}

/// Step 1's top viewpoint: the best one at least min_distance_m from the start, else the best.
int topViewpoint(const RefinementCluster& cluster, const std::vector<int>& order,
                 const Vec3& start_W, double min_distance_m) {
  for (const int v : order) {
    if ((cluster.viewpoints[static_cast<std::size_t>(v)].position_W - start_W).norm() >=
        min_distance_m) {
      return v;
    }
  }
  return order.front();
}

}  // namespace

std::string_view toString(RefinementStatus status) {
  switch (status) {
    case RefinementStatus::kRefined:
      return "refined";
    case RefinementStatus::kSingleCluster:
      return "single-cluster";
  }
  return "?";
}

void LocalRefinementConfig::validate() const {
  constexpr const char* kOwner = "LocalRefinementConfig";
  checkField(max_clusters >= 1, kOwner, "max_clusters", max_clusters, "must be >= 1");
  checkField(std::isfinite(radius_m) && radius_m > 0.0, kOwner, "radius_m", radius_m,
             "must be finite and > 0 m");
  checkField(max_viewpoints >= 1, kOwner, "max_viewpoints", max_viewpoints, "must be >= 1");
  checkField(std::isfinite(max_decay) && max_decay >= 0.0 && max_decay <= 1.0, kOwner, "max_decay",
             max_decay, "must be in [0, 1]");
  checkField(std::isfinite(min_distance_m) && min_distance_m >= 0.0, kOwner, "min_distance_m",
             min_distance_m, "must be finite and >= 0 m");
  limits.validate("LocalRefinementConfig.limits");
  checkField(std::isfinite(direction_weight_s_per_rad) && direction_weight_s_per_rad >= 0.0, kOwner,
             "direction_weight_s_per_rad", direction_weight_s_per_rad,
             "must be finite and >= 0 s/rad");
}

double refinementEdgeCost(const LocalRefinementConfig& config, const Vec3& from_W,
                          double from_yaw_rad, const Vec3& to_W, double to_yaw_rad, double length_m,
                          const Vec3& velocity_W) {
  double t_pos = length_m / config.limits.max_speed_m_s;
  if (config.velocity_direction_term && velocity_W.norm() > 1e-3) {
    const Vec3 d = to_W - from_W;
    if (d.norm() > 0.0) {
      const double c = std::clamp(velocity_W.normalized().dot(d.normalized()), -1.0, 1.0);
      t_pos += config.direction_weight_s_per_rad * std::acos(c);
    }
  }
  const double t_yaw = angleDistance(from_yaw_rad, to_yaw_rad) / config.limits.max_yaw_rate_rad_s;
  return std::max(t_pos, t_yaw);
}

RefinementResult refineLocalTour(const RefinementStart& start,
                                 std::span<const RefinementCluster> tour,
                                 const LocalRefinementConfig& config,
                                 const PathLengthFn& path_length) {
  config.validate();
  checkInput(start, tour);
  const auto length = [&](const Vec3& a, const Vec3& b) {
    if (!path_length) return (b - a).norm();
    const double l = path_length(a, b);
    if (!std::isfinite(l) || l < 0.0) {
      fail("refineLocalTour: the path-length function returned ", l, " from (", a.transpose(),
           ") to (", b.transpose(), "); it must be finite and >= 0");
    }
    return l;
  };
  const auto startCost = [&](const RefinementViewpoint& v) {
    return refinementEdgeCost(config, start.position_W, start.yaw_rad, v.position_W, v.yaw_rad,
                              length(start.position_W, v.position_W), start.velocity_W);
  };

  RefinementResult result;
  // 1. Window.
  const int limit = std::min(static_cast<int>(tour.size()), config.max_clusters);
  std::vector<std::vector<int>> orders;
  for (int k = 0; k < limit; ++k) {
    const RefinementCluster& cluster = tour[static_cast<std::size_t>(k)];
    orders.push_back(byGain(cluster));
    const int top = topViewpoint(cluster, orders.back(), start.position_W, config.min_distance_m);
    const double distance =
        (cluster.viewpoints[static_cast<std::size_t>(top)].position_W - start.position_W).norm();
    if (k + 1 >= 2 && distance > config.radius_m) break;
  }
  const int window = static_cast<int>(orders.size());
  result.window = window;

  // 2. Candidates.
  for (int k = 0; k < window; ++k) {
    result.candidates.push_back(candidatesOf(tour[static_cast<std::size_t>(k)],
                                             orders[static_cast<std::size_t>(k)], start.position_W,
                                             config));
  }

  if (tour.size() == 1) {
    // FUEL's single-cluster rule.
    result.status = RefinementStatus::kSingleCluster;
    const RefinementCluster& cluster = tour.front();
    double best = kInf;
    int chosen = -1;
    for (const int v : result.candidates.front()) {
      const double c = startCost(cluster.viewpoints[static_cast<std::size_t>(v)]);
      if (c < best) {
        best = c;
        chosen = v;
      }
    }
    result.chosen = {chosen};
    result.cost_s = best;
    result.goal = cluster.viewpoints[static_cast<std::size_t>(chosen)];
    return result;
  }

  // 3. Layered shortest path (the last layer keeps its first candidate).
  result.status = RefinementStatus::kRefined;
  result.candidates.back().resize(1);
  std::vector<std::vector<double>> cost(static_cast<std::size_t>(window));
  std::vector<std::vector<int>> parent(static_cast<std::size_t>(window));
  const auto viewpoint = [&](int layer, int slot) -> const RefinementViewpoint& {
    const auto l = static_cast<std::size_t>(layer);
    return tour[l]
        .viewpoints[static_cast<std::size_t>(result.candidates[l][static_cast<std::size_t>(slot)])];
  };
  for (int k = 0; k < window; ++k) {
    const auto kk = static_cast<std::size_t>(k);
    const int n = static_cast<int>(result.candidates[kk].size());
    cost[kk].assign(static_cast<std::size_t>(n), kInf);
    parent[kk].assign(static_cast<std::size_t>(n), -1);
    for (int j = 0; j < n; ++j) {
      const RefinementViewpoint& to = viewpoint(k, j);
      if (k == 0) {
        cost[kk][static_cast<std::size_t>(j)] = startCost(to);
        continue;
      }
      const int m = static_cast<int>(result.candidates[kk - 1].size());
      for (int i = 0; i < m; ++i) {
        const RefinementViewpoint& from = viewpoint(k - 1, i);
        const double c = cost[kk - 1][static_cast<std::size_t>(i)] +
                         refinementEdgeCost(config, from.position_W, from.yaw_rad, to.position_W,
                                            to.yaw_rad, length(from.position_W, to.position_W));
        if (c < cost[kk][static_cast<std::size_t>(j)]) {
          cost[kk][static_cast<std::size_t>(j)] = c;
          parent[kk][static_cast<std::size_t>(j)] = i;
        }
      }
    }
  }
  std::vector<int> slots(static_cast<std::size_t>(window), 0);
  for (int k = window - 1; k > 0; --k) {
    const auto kk = static_cast<std::size_t>(k);
    slots[kk - 1] = parent[kk][static_cast<std::size_t>(slots[kk])];
  }
  result.cost_s = cost.back().front();
  for (int k = 0; k < window; ++k) {
    const auto kk = static_cast<std::size_t>(k);
    result.chosen.push_back(result.candidates[kk][static_cast<std::size_t>(slots[kk])]);
  }
  result.goal = tour.front().viewpoints[static_cast<std::size_t>(result.chosen.front())];
  return result;
}

}  // namespace stem::route
