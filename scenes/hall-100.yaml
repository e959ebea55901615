# A 100 x 100 x 10 m hall for the memory measurement of issue 15 (docs/benchmarks.md, "Memory"):
# the map's bounding box is 101 x 101 x 10.4 m (about 1.06e8 voxels at 0.1 m). Layout by rule:
# ground, four outer walls 10 m high, and square pillars 0.6 m wide on a 10 m grid (x, y in
# -45, -35, ..., 45). No target and no clues: an exploration-only scene (stem run --no-target is
# implied). Generated once by a loop over the grid; edit the rule here, not single pillars.
name: hall-100
description: >-
  Memory benchmark: a 100 x 100 x 10 m hall with 100 pillars on a 10 m grid; no target.
map_bounds: {min: [-50.5, -50.5, -0.2], max: [50.5, 50.5, 10.2]}
exploration_box: {min: [-50.0, -50.0, 0.0], max: [50.0, 50.0, 10.0]}
start: {position: [0.0, 0.0, 1.0], yaw: 0.0}
objects:
  - name: ground
    label: ground
    segmentation: marker
    shapes:
      - {type: box, size: [101.0, 101.0, 0.05], pose: {position: [0.0, 0.0, -0.025]}}
  - name: walls
    label: wall
    segmentation: marker
    shapes:
      - {type: box, size: [101.0, 0.2, 10.0], pose: {position: [0.0, 50.1, 5.0]}}
      - {type: box, size: [101.0, 0.2, 10.0], pose: {position: [0.0, -50.1, 5.0]}}
      - {type: box, size: [0.2, 101.0, 10.0], pose: {position: [50.1, 0.0, 5.0]}}
      - {type: box, size: [0.2, 101.0, 10.0], pose: {position: [-50.1, 0.0, 5.0]}}
  - name: pillars
    label: pillar
    segmentation: marker
    shapes:
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [-45, -45, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [-45, -35, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [-45, -25, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [-45, -15, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [-45, -5, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [-45, 5, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [-45, 15, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [-45, 25, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [-45, 35, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [-45, 45, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [-35, -45, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [-35, -35, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [-35, -25, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [-35, -15, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [-35, -5, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [-35, 5, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [-35, 15, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [-35, 25, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [-35, 35, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [-35, 45, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [-25, -45, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [-25, -35, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [-25, -25, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [-25, -15, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [-25, -5, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [-25, 5, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [-25, 15, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [-25, 25, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [-25, 35, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [-25, 45, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [-15, -45, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [-15, -35, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [-15, -25, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [-15, -15, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [-15, -5, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [-15, 5, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [-15, 15, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [-15, 25, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [-15, 35, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [-15, 45, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [-5, -45, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [-5, -35, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [-5, -25, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [-5, -15, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [-5, -5, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [-5, 5, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [-5, 15, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [-5, 25, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [-5, 35, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [-5, 45, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [5, -45, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [5, -35, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [5, -25, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [5, -15, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [5, -5, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [5, 5, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [5, 15, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [5, 25, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [5, 35, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [5, 45, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [15, -45, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [15, -35, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [15, -25, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [15, -15, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [15, -5, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [15, 5, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [15, 15, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [15, 25, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [15, 35, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [15, 45, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [25, -45, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [25, -35, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [25, -25, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [25, -15, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [25, -5, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [25, 5, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [25, 15, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [25, 25, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [25, 35, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [25, 45, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [35, -45, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [35, -35, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [35, -25, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [35, -15, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [35, -5, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [35, 5, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [35, 15, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [35, 25, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [35, 35, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [35, 45, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [45, -45, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [45, -35, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [45, -25, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [45, -15, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [45, -5, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [45, 5, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [45, 15, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [45, 25, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [45, 35, 5.0]}}
      - {type: box, size: [0.6, 0.6, 10.0], pose: {position: [45, 45, 5.0]}}
