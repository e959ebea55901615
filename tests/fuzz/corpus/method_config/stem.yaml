# STEM (the paper's Table of parameters): semantic gains, WMLP route by large neighbourhood search.
method: stem
priority: {alpha: 0.9, p_max: 8}
frontier:
  min_cluster_size: 0     # F_min
  min_coverage: 1         # viewpoints are filtered on the semantic gain (I_min) instead
  downsample: true
gain: {sigma_voxels: 2.0, window: 5, gamma: 4.0, min_gain: 10.0}   # I_min = 10
route: {solver: lns, objective: wmlp, max_rounds: 100}
loop: {target_pixel_fraction: 0.01, no_frontier_iterations: 10}
