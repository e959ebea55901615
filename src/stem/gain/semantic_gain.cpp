#include "stem/gain/semantic_gain.h"

#include <utility>

#include "stem/core/error.h"

namespace stem::gain {
std::string_view toString(GainWeighting weighting) {
  return weighting == GainWeighting::kBelief ? "belief" : "diffusion";
}

GainWeighting parseGainWeighting(std::string_view name, std::string_view where) {
  if (name == "diffusion") return GainWeighting::kDiffusion;
  if (name == "belief") return GainWeighting::kBelief;
  fail(where, " = '", name, "': accepted values are diffusion, belief");
}

void GainConfig::validate() const {
  try {
    diffusion.validate();
    evaluator.validate();
    belief.validate();
  } catch (const Error& e) {
    fail("GainConfig: ", e.what());
  }
}

SemanticGain::SemanticGain(const GainConfig& config, const GridGeometry& geometry)
    : config_((config.validate(), config)),
      geometry_(geometry),
      diffusion_(config.diffusion, geometry),
      evaluator_(config.evaluator),
      clues_(config.belief, geometry, config.diffusion.p_max) {
  if (config_.weighting == GainWeighting::kBelief) {
    belief_memo_.assign(static_cast<std::size_t>(clues_.numCells()), 0.0f);
    belief_memo_version_.assign(static_cast<std::size_t>(clues_.numCells()), 0);
  }
}

void SemanticGain::updateClues(const map::PriorityGrid& priorities,
                               const map::OccupancyGrid& occupancy, const IndexBox& changed) {
  if (config_.weighting == GainWeighting::kBelief) clues_.update(priorities, occupancy, changed);
}

double SemanticGain::clueEvidence(VoxelAddress a) {
  const auto cell = static_cast<std::size_t>(clues_.cellOf(a));
  const std::uint64_t stamp = clues_.version() + 1;
  if (belief_memo_version_[cell] != stamp) {
    belief_memo_[cell] =
        static_cast<float>(clues_.relatedness(clues_.cellCenter(clues_.cellOf(a))));
    belief_memo_version_[cell] = stamp;
  }
  return belief_memo_[cell];
}

void SemanticGain::chooseBest(ClusterGains& g) const {
  g.best = -1;
  g.best_any = -1;
  for (std::size_t k = 0; k < g.gains.size(); ++k) {
    if (evaluator_.keeps(g.gains[k]) &&
        (g.best < 0 || g.gains[k] > g.gains[static_cast<std::size_t>(g.best)])) {
      g.best = static_cast<int>(k);
    }
    if (g.gains[k] > 0 &&
        (g.best_any < 0 || g.gains[k] > g.gains[static_cast<std::size_t>(g.best_any)])) {
      g.best_any = static_cast<int>(k);
    }
  }
}

void SemanticGain::assignBeliefGains(const frontier::FrontierMap& frontiers) {
  double n = 0.0, s = 0.0;
  for (const frontier::FrontierCluster& cluster : frontiers.clusters()) {
    n += static_cast<double>(cluster.coverage_cells.size());
    for (const VoxelAddress a : cluster.coverage_cells) s += clueEvidence(a);
  }
  const double m =
      s > 0.0 && !target_resolved_ ? config_.belief.clue_mass * clues_.maxRelatedness() : 0.0;
  clue_mass_ = m;
  clue_sum_ = s;
  for (const frontier::FrontierCluster& cluster : frontiers.clusters()) {
    ClusterGains& g = cache_.at(cluster.id).gains;
    for (std::size_t k = 0; k < g.gains.size(); ++k) {
      g.gains[k] = (1.0 - m) * g.visible[k] + (s > 0.0 ? m * n * g.clue_sums[k] / s : 0.0);
    }
    chooseBest(g);
  }
}

std::vector<PlannerNode> SemanticGain::nodesWithoutMinGain(
    const frontier::FrontierMap& frontiers) const {
  std::vector<PlannerNode> out;
  for (const frontier::FrontierCluster& cluster : frontiers.clusters()) {
    const ClusterGains* g = clusterGains(cluster.id);
    if (g == nullptr || g->best_any < 0) continue;
    out.push_back(node(cluster, *g, static_cast<std::size_t>(g->best_any)));
  }
  return out;
}

PlannerNode SemanticGain::node(const frontier::FrontierCluster& cluster, const ClusterGains& g,
                               std::size_t k) const {
  const frontier::Viewpoint& vp = cluster.viewpoints[k];
  const double clue_share = clue_sum_ > 0.0 ? clue_mass_ * g.clue_sums[k] / clue_sum_ : 0.0;
  return PlannerNode{cluster.id, vp.id,        vp.position_W, vp.yaw_rad,
                     g.gains[k], g.visible[k], clue_share};
}

const ClusterGains* SemanticGain::clusterGains(frontier::ClusterId id) const {
  const auto it = cache_.find(id);
  return it == cache_.end() ? nullptr : &it->second.gains;
}

void SemanticGain::evaluate(const map::OccupancyGrid& occupancy,
                            const frontier::FrontierMap& frontiers,
                            const frontier::FrontierCluster& cluster, ClusterGains& out) {
  out.cluster = cluster.id;
  out.gains.assign(cluster.viewpoints.size(), 0.0);
  out.visible.assign(cluster.viewpoints.size(), 0);
  out.clue_sums.assign(cluster.viewpoints.size(), 0.0);
  out.evaluated_iteration = iteration_;
  for (std::size_t k = 0; k < cluster.viewpoints.size(); ++k) {
    const frontier::Viewpoint& vp = cluster.viewpoints[k];
    std::span<const VoxelAddress> visible = vp.covered;
    if (config_.recast_visibility) {
      frontier::visibleVoxels(occupancy, frontiers.config().camera, vp.position_W, vp.yaw_rad,
                              cluster.coverage_cells, visible_flags_);
      visible_cells_.clear();
      for (std::size_t c = 0; c < cluster.coverage_cells.size(); ++c) {
        if (visible_flags_[c] != 0) visible_cells_.push_back(cluster.coverage_cells[c]);
      }
      visible = visible_cells_;
    }
    if (config_.weighting == GainWeighting::kBelief) {
      double sum = 0.0;
      for (const VoxelAddress a : visible) sum += clueEvidence(a);
      out.clue_sums[k] = sum;
      out.gains[k] = static_cast<double>(visible.size());  // assignBeliefGains sets the gain
    } else {
      out.gains[k] = evaluator_.gain(visible, diffusion_);
    }
    out.visible[k] = static_cast<int>(visible.size());
    ++stats_.viewpoints_evaluated;
  }
  chooseBest(out);
}

const std::vector<PlannerNode>& SemanticGain::update(const map::PriorityGrid& priorities,
                                                     const map::OccupancyGrid& occupancy,
                                                     const frontier::FrontierMap& frontiers,
                                                     const Vec3& robot_position_W) {
  if (priorities.geometry() != geometry_ || occupancy.geometry() != geometry_) {
    fail(
        "SemanticGain::update: the priority and occupancy grids must have the geometry the "
        "SemanticGain was built with");
  }
  if (!robot_position_W.allFinite()) fail("SemanticGain::update: non-finite robot_position_W");
  ++iteration_;
  stats_ = {};
  const IndexBox region = diffusion_.localBox(robot_position_W);

  // Pass 1: which clusters are new; pass 2: drop the clusters that disappeared (kStemOriginal: and
  // forget D of their voxels that are no longer frontiers, which would otherwise keep feeding their
  // neighbours); pass 3: diffusion and gains.
  is_new_.clear();
  for (const frontier::FrontierCluster& cluster : frontiers.clusters()) {
    ++stats_.clusters;
    auto [it, inserted] = cache_.try_emplace(cluster.id);
    it->second.seen = iteration_;
    is_new_.push_back(inserted ? 1 : 0);
  }
  const bool original = config_.diffusion.mode == DiffusionMode::kStemOriginal;
  for (auto it = cache_.begin(); it != cache_.end();) {
    if (it->second.seen != iteration_) {
      ++stats_.clusters_dropped;
      for (const VoxelAddress a : it->second.voxels) {
        if (!frontiers.isFrontier(a)) diffusion_.reset(a);
      }
      it = cache_.erase(it);
    } else {
      ++it;
    }
  }
  std::size_t index = 0;
  const bool belief = config_.weighting == GainWeighting::kBelief;
  for (const frontier::FrontierCluster& cluster : frontiers.clusters()) {
    Entry& entry = cache_.at(cluster.id);
    bool reevaluate = false;
    if (belief) {
      // No diffusion: the weights come from the clue field, which changes only with its version.
      const bool is_new = is_new_[index++] != 0;
      stats_.clusters_new += is_new ? 1 : 0;
      reevaluate = is_new || (config_.rescore && (entry.clue_version != clues_.version() ||
                                                  config_.recast_visibility));
      entry.clue_version = clues_.version();
    } else if (is_new_[index++] != 0) {
      ++stats_.clusters_new;
      if (original) entry.voxels = cluster.voxels;
      diffusion_.diffuse(priorities, cluster.voxels);
      stats_.voxels_diffused += diffusion_.lastStats().voxels_processed;
      stats_.voxels_changed += diffusion_.lastStats().voxels_changed;
      reevaluate = true;
    } else if (!cluster.index_box.intersected(region).empty()) {
      ++stats_.clusters_in_region;
      region_voxels_.clear();
      for (const VoxelAddress a : cluster.voxels) {
        if (region.contains(geometry_.addressToIndex(a))) region_voxels_.push_back(a);
      }
      changed_.clear();
      diffusion_.diffuse(priorities, region_voxels_, &changed_);
      stats_.voxels_diffused += diffusion_.lastStats().voxels_processed;
      stats_.voxels_changed += diffusion_.lastStats().voxels_changed;
      reevaluate = config_.rescore && (!changed_.empty() || config_.recast_visibility);
    }
    if (reevaluate) {
      ++stats_.clusters_reevaluated;
      evaluate(occupancy, frontiers, cluster, entry.gains);
    }
  }

  if (belief) assignBeliefGains(frontiers);
  nodes_.clear();
  for (const frontier::FrontierCluster& cluster : frontiers.clusters()) {
    const ClusterGains& g = cache_.at(cluster.id).gains;
    if (g.best < 0) continue;
    nodes_.push_back(node(cluster, g, static_cast<std::size_t>(g.best)));
  }
  stats_.nodes = static_cast<int>(nodes_.size());
  return nodes_;
}

}  // namespace stem::gain
