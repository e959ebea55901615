# Ablation: STEM's semantic gains and filtering, route = shortest open TSP path (gains ignored).
method: tsp
frontier: {min_cluster_size: 0, min_coverage: 1, downsample: true}
gain: {sigma_voxels: 2.0, window: 5, gamma: 4.0, min_gain: 10.0}
route: {solver: tsp, objective: tsp-open}
