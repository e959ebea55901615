# STEM as the authors' code ran when the paper's tables were made (stem_original.md), with double
# precision gains instead of the original's int / uint16 wraps:
#   recursive frontier diffusion with the 0.9 / 0.1 temporal update (section 2),
#   gains of a cluster kept from its creation (section 2.3),
#   the original's priority update (alpha 0.9 per point, first observation 0.9 p) and radius outlier
#   removal (0.2 m, 3 neighbours) with a 0.08 m voxel leaf (section 1.3),
#   completion on the 12th iteration without a node (section 5.2),
#   object viewpoints (sections 3.4-3.6) and local refinement (section 4.4), see the last line.
method: stem-original
priority: {alpha: 0.9, p_max: 8, one_update_per_voxel: false, first_observation_from_zero: true}
perception: {voxel_leaf_m: 0.08, outlier_filter: radius, radius_m: 0.2, radius_min_neighbours: 3}
frontier:
  min_cluster_size: 0
  min_coverage: 1
  downsample: true
gain:
  sigma_voxels: 2.0
  window: 5
  gamma: 4.0
  min_gain: 10.0
  diffusion_mode: stem_original
  rescore: false
route: {solver: lns, objective: wmlp, max_rounds: 100}
loop: {target_pixel_fraction: 0.01, no_frontier_iterations: 12}
# Object mode (objects clustered from the priority map; their viewpoints replace the frontier
# viewpoints while any exist) and FUEL's local refinement of the WMLP tour's first clusters.
search: {object_viewpoints: true, local_refinement: true}
