# stem: our best method (the default of `stem run`). The paper's STEM (config/stem-paper.yaml) plus
# the switches of issue 13 that measured as helping (docs/results.md, "Semantic study"):
#   gain.weighting belief         viewpoint gains are the normalised target belief a viewpoint
#                                 reveals (uniform prior + clues, gain/clue_field.h)
#   search.expected_time          the route minimises (a lower bound of) the expected time to find
#                                 the target: node weights are the belief each viewpoint reveals
#                                 (unknown volume seen + clue share), the belief beyond every node
#                                 weighs the route's end (gain/expected_time.h)
#   search.semantic_range_m 6     labelled pixels up to 6 m update the priority map (map: 3 m)
#   search.fallback_to_any_gain   when no viewpoint reaches I_min, visit every remaining frontier
#   search.coverage_after_target  once the target is found, finish the exploration on the TSP
#   search.target_sightings       target pixels below the detection threshold get a look from
#                                 close by, with the belief 0.9 of the whole search
#                                 (gain/target_sightings.h)
method: stem
priority: {alpha: 0.9, p_max: 8}
frontier:
  min_cluster_size: 0     # F_min
  min_coverage: 1         # viewpoints are filtered on the semantic gain (I_min) instead
  downsample: true
gain:
  sigma_voxels: 2.0
  window: 5
  gamma: 4.0
  min_gain: 10.0          # I_min = 10
  weighting: belief
  # clue_mass 0.8: a p_max clue (blood, a dog) claims 80 % of the belief, the uniform prior keeps
  # 20 % (docs/results.md, "Background of the clue field"; 0.5 before).
  belief: {kernel_sigma_m: 1.5, kernel_radius_m: 4.5, clue_mass: 0.8}
route: {solver: lns, objective: wmlp, max_rounds: 100}
loop: {target_pixel_fraction: 0.01, no_frontier_iterations: 10}
search: {semantic_range_m: 6.0, fallback_to_any_gain: true, coverage_after_target: true,
         expected_time: true, target_sightings: true}
