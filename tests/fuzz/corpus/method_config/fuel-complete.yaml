# FUEL tuned for complete exploration (paper's "FUEL-complete"): F_min 0, I_min 5 in the
# earthquake scene and 0 in the cave, gamma 0, TSP route, every frontier voxel counts.
method: fuel-complete
frontier:
  min_cluster_size: 0
  min_coverage: 5
  downsample: false
gain: {gamma: 0.0, min_gain: 5.0}
route: {solver: tsp, objective: tsp-open}
per_scene:
  cave:                     # I_min = 0: every viewpoint that sees at least one cell
    frontier: {min_coverage: 1}
    gain: {min_gain: 0.0}
  cave-gen:
    frontier: {min_coverage: 1}
    gain: {min_gain: 0.0}
