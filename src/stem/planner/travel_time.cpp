#include "stem/planner/travel_time.h"

#include <algorithm>
#include <cmath>

#include "stem/core/error.h"

namespace stem::planner {

void TravelTimeConfig::validate() const {
  constexpr const char* kOwner = "TravelTimeConfig";
  limits.validate("TravelTimeConfig.limits");
  checkField(std::isfinite(direction_weight_s_per_rad) && direction_weight_s_per_rad >= 0, kOwner,
             "direction_weight_s_per_rad", direction_weight_s_per_rad, "must be finite and >= 0");
  checkField(std::isfinite(unreachable_length_m) && unreachable_length_m > 0, kOwner,
             "unreachable_length_m", unreachable_length_m, "must be finite and > 0 m");
  checkField(std::isfinite(retry_unreachable_after_m) && retry_unreachable_after_m >= 0, kOwner,
             "retry_unreachable_after_m", retry_unreachable_after_m,
             "must be finite and >= 0 m (0 = search every update)");
  checkField(update_max_expansions >= 0, kOwner, "update_max_expansions", update_max_expansions,
             "must be >= 0 node expansions (0 = no limit)");
  astar.validate();
}

TravelTimeMatrix::TravelTimeMatrix(const TravelTimeConfig& config)
    : config_(config), astar_((config.validate(), config.astar)) {}

double TravelTimeMatrix::travelTime(double length_m, double yaw_from_rad, double yaw_to_rad) const {
  return std::max(length_m / config_.limits.max_speed_m_s,
                  angleDistance(yaw_from_rad, yaw_to_rad) / config_.limits.max_yaw_rate_rad_s);
}

bool TravelTimeMatrix::failedNear(std::int64_t id, const Vec3& p_W) const {
  auto it = failures_.find(id);
  if (it == failures_.end()) return false;
  return std::any_of(it->second.begin(), it->second.end(), [&](const Vec3& q) {
    return (q - p_W).norm() < config_.retry_unreachable_after_m;
  });
}

void TravelTimeMatrix::rememberFailure(std::int64_t id, const Vec3& p_W) {
  constexpr std::size_t kMaxFailuresPerViewpoint = 16;
  std::vector<Vec3>& list = failures_[id];
  if (list.size() == kMaxFailuresPerViewpoint) list.erase(list.begin());  // forget the oldest
  list.push_back(p_W);
}

double TravelTimeMatrix::lengthOrRememberedFailure(const map::OccupancyGrid& grid,
                                                   const Vec3& from_W, std::int64_t from_id,
                                                   const TravelNode& to, bool& ok) {
  if (config_.retry_unreachable_after_m > 0 &&
      (failedNear(to.id, from_W) || (from_id >= 0 && failedNear(from_id, to.position_W)))) {
    ok = false;
    return config_.unreachable_length_m;
  }
  ++last_computed_;
  const motion::PathResult r = astar_.search(grid, from_W, to.position_W);
  last_expansions_ += r.expansions;
  ok = r.ok();
  // Only failures of the search itself are remembered: a blocked start says nothing about `to`.
  if (r.status == motion::PathStatus::kBudgetExhausted || r.status == motion::PathStatus::kNoPath) {
    rememberFailure(to.id, from_W);
    if (from_id >= 0) rememberFailure(from_id, to.position_W);
  }
  return ok ? r.length_m : config_.unreachable_length_m;
}

bool TravelTimeMatrix::budgetSpent(std::int64_t budget) const {
  return config_.update_max_expansions > 0 && last_expansions_ >= budget;
}

void TravelTimeMatrix::clearCache() {
  ids_.clear();
  failures_.clear();
  lengths_.clear();
  ok_.clear();
  estimated_.clear();
}

void TravelTimeMatrix::update(const map::OccupancyGrid& grid, const Pose& robot,
                              std::span<const TravelNode> viewpoints,
                              const Vec3& robot_velocity_W) {
  if (!robot.isFinite())
    fail("TravelTimeMatrix::update: robot pose ", robot.toString(), " is not finite");
  if (!robot_velocity_W.allFinite()) fail("TravelTimeMatrix::update: robot velocity is not finite");
  std::unordered_map<std::int64_t, int> new_index;
  for (std::size_t k = 0; k < viewpoints.size(); ++k) {
    const TravelNode& v = viewpoints[k];
    if (!v.position_W.allFinite() || !std::isfinite(v.yaw_rad)) {
      fail("TravelTimeMatrix::update: viewpoint ", k, " (id ", v.id, ") has a non-finite pose");
    }
    if (!new_index.emplace(v.id, static_cast<int>(k) + 1).second) {
      fail("TravelTimeMatrix::update: viewpoint id ", v.id, " appears twice");
    }
  }
  std::unordered_map<std::int64_t, int> old_index;
  for (std::size_t k = 1; k < ids_.size(); ++k) old_index.emplace(ids_[k], static_cast<int>(k));
  const std::size_t old_n = ids_.size();

  const int n = static_cast<int>(viewpoints.size()) + 1;
  const auto sn = static_cast<std::size_t>(n);
  std::vector<double> lengths(sn * sn, 0.0);
  std::vector<std::uint8_t> ok(sn * sn, 1);
  std::vector<int> old_of(sn, -1);
  for (int i = 1; i < n; ++i) {
    auto it = old_index.find(viewpoints[static_cast<std::size_t>(i - 1)].id);
    if (it != old_index.end()) old_of[static_cast<std::size_t>(i)] = it->second;
  }
  last_computed_ = 0;
  last_estimated_ = 0;
  last_expansions_ = 0;
  std::vector<std::uint8_t> estimated(sn * sn, 0);
  const auto node_of = [&](int i) -> const TravelNode& {
    return viewpoints[static_cast<std::size_t>(i - 1)];
  };
  const auto set = [&](int i, int j, double l, bool reached, bool estimate) {
    const std::size_t ij = static_cast<std::size_t>(i) * sn + static_cast<std::size_t>(j);
    const std::size_t ji = static_cast<std::size_t>(j) * sn + static_cast<std::size_t>(i);
    lengths[ij] = lengths[ji] = l;
    ok[ij] = ok[ji] = reached;
    estimated[ij] = estimated[ji] = estimate;
  };
  // Robot row (and mirrored column), always recomputed (except remembered failures); under a
  // budget the nearest viewpoint first.
  std::erase_if(failures_, [&](const auto& entry) { return !new_index.contains(entry.first); });
  // The grid does not change during the update: its searches share the coarse lattice's memory.
  const motion::AStarBatch batch(&astar_);
  std::vector<std::pair<double, int>> robot_jobs;
  for (int j = 1; j < n; ++j)
    robot_jobs.emplace_back((node_of(j).position_W - robot.position_W).norm(), j);
  const bool nearest_first = config_.update_max_expansions > 0;
  if (nearest_first) std::sort(robot_jobs.begin(), robot_jobs.end());
  // The robot row may use half of the budget, so that new pairs are never starved.
  for (const auto& [straight_m, j] : robot_jobs) {
    if (budgetSpent(config_.update_max_expansions / 2)) {
      set(0, j, straight_m, true, true);
      ++last_estimated_;
      continue;
    }
    bool reached = false;
    const double l = lengthOrRememberedFailure(grid, robot.position_W, -1, node_of(j), reached);
    set(0, j, l, reached, false);
  }
  // Viewpoint pairs: cached when both ids are known and the length was searched, else searched
  // once (under a budget the nearest pairs first) and mirrored.
  std::vector<std::pair<double, std::pair<int, int>>> pair_jobs;
  for (int i = 1; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      const int oi = old_of[static_cast<std::size_t>(i)];
      const int oj = old_of[static_cast<std::size_t>(j)];
      if (oi > 0 && oj > 0) {
        const std::size_t a = static_cast<std::size_t>(oi) * old_n + static_cast<std::size_t>(oj);
        if (!estimated_[a]) {
          set(i, j, lengths_[a], ok_[a] != 0, false);
          continue;
        }
      }
      pair_jobs.push_back(
          {(node_of(i).position_W - node_of(j).position_W).norm(), std::pair{i, j}});
    }
  }
  if (nearest_first) std::sort(pair_jobs.begin(), pair_jobs.end());
  const int searches_before_pairs = last_computed_;
  for (const auto& [straight_m, pair] : pair_jobs) {
    const auto [i, j] = pair;
    // At least one pair is searched per update, so every pair is searched eventually.
    if (budgetSpent(config_.update_max_expansions) && last_computed_ > searches_before_pairs) {
      set(i, j, straight_m, true, true);
      ++last_estimated_;
      continue;
    }
    // Search from the smaller id to the larger one, so the length of a pair does not depend on
    // the order of the viewpoint list.
    const TravelNode& a = node_of(i);
    const TravelNode& b = node_of(j);
    bool reached = false;
    const double l = a.id < b.id ? lengthOrRememberedFailure(grid, a.position_W, a.id, b, reached)
                                 : lengthOrRememberedFailure(grid, b.position_W, b.id, a, reached);
    set(i, j, l, reached, false);
  }
  ids_.assign(sn, -1);
  for (int i = 1; i < n; ++i)
    ids_[static_cast<std::size_t>(i)] = viewpoints[static_cast<std::size_t>(i - 1)].id;
  lengths_ = std::move(lengths);
  ok_ = std::move(ok);
  estimated_ = std::move(estimated);

  costs_ = route::CostMatrix(n, 0.0);
  auto yawOf = [&](int i) {
    return i == 0 ? robot.yaw_rad : viewpoints[static_cast<std::size_t>(i - 1)].yaw_rad;
  };
  const double speed = robot_velocity_W.norm();
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      if (i == j) continue;
      const double l = lengths_[static_cast<std::size_t>(i) * sn + static_cast<std::size_t>(j)];
      double t_pos = l / config_.limits.max_speed_m_s;
      if (i == 0 && config_.velocity_direction_term && speed > 1e-3) {
        const Vec3 d = viewpoints[static_cast<std::size_t>(j - 1)].position_W - robot.position_W;
        if (d.norm() > 1e-9) {
          const double c = std::clamp(robot_velocity_W.dot(d) / (speed * d.norm()), -1.0, 1.0);
          t_pos += config_.direction_weight_s_per_rad * std::acos(c);
        }
      }
      costs_(i, j) =
          std::max(t_pos, angleDistance(yawOf(i), yawOf(j)) / config_.limits.max_yaw_rate_rad_s);
    }
  }
}

double TravelTimeMatrix::pathLength(int from, int to) const {
  const int n = costs_.size();
  if (from < 0 || to < 0 || from >= n || to >= n) {
    fail("TravelTimeMatrix::pathLength: node (", from, ", ", to, ") outside [0, ", n, ")");
  }
  return lengths_[static_cast<std::size_t>(from) * static_cast<std::size_t>(n) +
                  static_cast<std::size_t>(to)];
}

bool TravelTimeMatrix::reachable(int from, int to) const {
  const int n = costs_.size();
  if (from < 0 || to < 0 || from >= n || to >= n) {
    fail("TravelTimeMatrix::reachable: node (", from, ", ", to, ") outside [0, ", n, ")");
  }
  return ok_[static_cast<std::size_t>(from) * static_cast<std::size_t>(n) +
             static_cast<std::size_t>(to)] != 0;
}

}  // namespace stem::planner
