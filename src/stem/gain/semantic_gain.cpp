#include "stem/gain/semantic_gain.h"

#include <utility>

#include "stem/core/error.h"

namespace stem::gain {
namespace {

bool sameGeometry(const GridGeometry& a, const GridGeometry& b) {
  return a.dims() == b.dims() && a.origin() == b.origin() && a.resolution() == b.resolution();
}

}  // namespace

void GainConfig::validate() const {
  try {
    diffusion.validate();
    evaluator.validate();
  } catch (const Error& e) {
    fail("GainConfig: ", e.what());
  }
}

SemanticGain::SemanticGain(const GainConfig& config, const GridGeometry& geometry)
    : config_((config.validate(), config)),
      geometry_(geometry),
      diffusion_(config.diffusion, geometry),
      evaluator_(config.evaluator) {}

const ClusterGains* SemanticGain::clusterGains(frontier::ClusterId id) const {
  const auto it = cache_.find(id);
  return it == cache_.end() ? nullptr : &it->second.gains;
}

void SemanticGain::evaluate(const OccupancyGrid& occupancy, const frontier::FrontierMap& frontiers,
                            const frontier::FrontierCluster& cluster, ClusterGains& out) {
  out.cluster = cluster.id;
  out.gains.assign(cluster.viewpoints.size(), 0.0);
  out.visible.assign(cluster.viewpoints.size(), 0);
  out.best = -1;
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
    out.gains[k] = evaluator_.gain(visible, diffusion_);
    out.visible[k] = static_cast<int>(visible.size());
    ++stats_.viewpoints_evaluated;
    if (evaluator_.keeps(out.gains[k]) &&
        (out.best < 0 || out.gains[k] > out.gains[static_cast<std::size_t>(out.best)])) {
      out.best = static_cast<int>(k);
    }
  }
}

const std::vector<PlannerNode>& SemanticGain::update(const PriorityGrid& priorities,
                                                     const OccupancyGrid& occupancy,
                                                     const frontier::FrontierMap& frontiers,
                                                     const Vec3& robot_position_W) {
  if (!sameGeometry(priorities.geometry(), geometry_) ||
      !sameGeometry(occupancy.geometry(), geometry_)) {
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
  for (const frontier::FrontierCluster& cluster : frontiers.clusters()) {
    Entry& entry = cache_.at(cluster.id);
    bool reevaluate = false;
    if (is_new_[index++] != 0) {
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
      reevaluate = !changed_.empty() || config_.recast_visibility;
    }
    if (reevaluate) {
      ++stats_.clusters_reevaluated;
      evaluate(occupancy, frontiers, cluster, entry.gains);
    }
  }

  nodes_.clear();
  for (const frontier::FrontierCluster& cluster : frontiers.clusters()) {
    const ClusterGains& g = cache_.at(cluster.id).gains;
    if (g.best < 0) continue;
    const auto best = static_cast<std::size_t>(g.best);
    const frontier::Viewpoint& vp = cluster.viewpoints[best];
    nodes_.push_back(
        PlannerNode{cluster.id, vp.id, vp.position_W, vp.yaw_rad, g.gains[best], g.visible[best]});
  }
  stats_.nodes = static_cast<int>(nodes_.size());
  return nodes_;
}

}  // namespace stem::gain
