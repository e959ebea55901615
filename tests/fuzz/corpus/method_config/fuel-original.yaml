# FUEL as published (paper's baseline "FUEL-original"): pure coverage gain (gamma 0), F_min 100,
# I_min 20 (the paper's value; FUEL ships 15), TSP route, down-sampled coverage cells.
method: fuel-original
frontier:
  min_cluster_size: 100   # F_min
  min_coverage: 20
  downsample: true
gain: {gamma: 0.0, min_gain: 20.0}
route: {solver: tsp, objective: tsp-open}
