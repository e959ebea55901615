# Ablation: STEM's semantic gains and filtering, route = the highest-gain node first.
method: greedy
frontier: {min_cluster_size: 0, min_coverage: 1, downsample: true}
gain: {sigma_voxels: 2.0, window: 5, gamma: 4.0, min_gain: 10.0}
route: {solver: greedy, objective: wmlp}
