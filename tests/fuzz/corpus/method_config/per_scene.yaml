method: custom
map: {resolution_m: 0.2, inflation_radius_m: 0.3}
route: {solver: greedy, objective: mlp}
path: {max_plan_length_m: 4, optimistic_costs: false}
motion: {max_speed_m_s: 1.0}
per_scene:
  cave: {gain: {min_gain: 0}, loop: {stop_on_target: true}}
  earthquake: {frontier: {min_cluster_size: 5}}
