# The paper's Earthquake world, rebuilt from the published layout (stem_original.md section 7.1).
# World frame = the original's world frame (the model is included at z + 0.2; all numbers below are
# world coordinates). Meshes that are absent from the original repository (table, dog, human,
# spills, debris, glass) become boxes; their extents are stated per object and explained in
# docs/scenes.md ("earthquake"). Semantic segmentation follows the original: only the ArUco marker
# cubes carry labels (segmentation: marker), with the ids/labels of the published marker table.
name: earthquake
description: >-
  Paper's Earthquake world: walls, pillars, debris, a human lying behind wall_1 with blood and a
  dog nearby, a table cluster (table, flashlight, carpet, plant), rubble; 12 x 12 x 1.5 m box.
# The original map is 12 x 12 x 1.5 m from z = -0.2 (top 1.3 m), smaller than its 1.5 m box; the
# map here reaches 1.6 m so the box lies inside it.
map_bounds: {min: [-6.0, -6.0, -0.2], max: [6.0, 6.0, 1.6]}
exploration_box: {min: [-6.0, -6.0, 0.0], max: [6.0, 6.0, 1.5]}
# Start (-4.5, -4.5, 0.05), yaw 1.57, after the 1 m take-off.
start: {position: [-4.5, -4.5, 1.0], yaw: 1.57}
target: {label: human}

objects:
  - name: ground
    label: ground
    segmentation: marker   # no ground markers in the original: the ground shows background
    shapes:
      - {type: box, size: [13.0, 13.0, 0.051], pose: {position: [0.426, 0.100, 0.0]}}

  # ---- obstacles (world AABBs of the published table) ----
  - name: wall_1            # thin wall hiding the human from the west
    label: wall
    segmentation: marker
    shapes:
      - {type: box, size: [0.028, 2.19, 1.48], pose: {position: [4.50, 0.525, 0.74]}}
  - name: wall_2            # diagonal wall from (-0.07, -3.0) to (-2.82, -0.41)
    label: wall
    segmentation: marker
    shapes:
      - {type: box, size: [3.748, 0.028, 1.45], pose: {position: [-1.445, -1.705, 0.725], yaw: 2.3861}}
  - name: pillar_1          # lying cylinder; axis yaw 0.105 rad fits its AABB (sign not recoverable)
    shapes:
      - type: cylinder
        radius: 0.304
        length: 4.073
        pose: {position: [-1.43, 2.98, 0.304], rpy: [0.0, 1.5708, 0.105]}
  - name: pillar_2
    shapes:
      - {type: cylinder, radius: 0.154, length: 2.124, pose: {position: [-2.931, -3.068, 1.062]}}
  - name: pillar_3
    shapes:
      - {type: cylinder, radius: 0.154, length: 2.059, pose: {position: [3.187, -2.446, 1.0295]}}
  - name: link_6
    shapes:
      - {type: box, size: [0.214, 0.242, 0.557], pose: {position: [3.366, 0.796, 0.306]}}
  - name: link_6_clone
    shapes:
      - {type: box, size: [0.214, 0.242, 0.480], pose: {position: [1.810, 2.189, 0.264]}}

  # ---- the target: human lying on the floor behind wall_1, body axis along +y ----
  # Mesh person_standing x 0.7 is absent: a box 0.48 x 1.25 x 0.32 m under its four markers.
  - name: human
    label: human
    segmentation: marker
    target: true
    shapes:
      - {type: box, size: [0.48, 1.25, 0.32], pose: {position: [4.96, 0.845, 0.16]}}
    markers:
      - {position: [5.068, 1.391, 0.446], edge: 0.202}
      - {position: [4.760, 0.468, 0.432], edge: 0.202}
      - {position: [4.829, 0.984, 0.453], edge: 0.202}
      - {position: [5.181, 0.815, 0.408], edge: 0.202}

  # ---- clues near the human ----
  # coffee_spill "blood" mesh is absent: 0.3 x 0.3 x 0.01 m patches (blood_3 scaled x2, x3).
  - name: blood_spills
    label: blood
    segmentation: marker
    collision: false
    shapes:
      - {type: box, size: [0.3, 0.3, 0.01], pose: {position: [4.002, -1.196, 0.03]}}
      - {type: box, size: [0.3, 0.3, 0.01], pose: {position: [4.301, -0.747, 0.03]}}
      - {type: box, size: [0.6, 0.9, 0.01], pose: {position: [4.270, 1.958, 0.03]}}
      - {type: box, size: [0.3, 0.3, 0.01], pose: {position: [4.736, -0.285, 0.03]}}
    markers:
      - {position: [4.144, -0.945, 0.473], edge: 0.30}
      - {position: [4.429, 1.998, 0.485], edge: 0.30}
  # dog.dae x 0.02 is absent: a 0.7 x 0.25 x 0.45 m box (a medium dog) at its pose.
  - name: dog
    label: dog
    segmentation: marker
    shapes:
      - {type: box, size: [0.7, 0.25, 0.45], pose: {position: [4.922, 3.601, 0.225], yaw: 1.117}}
    markers:
      - {position: [4.620, 3.257, 0.536], edge: 0.20}

  # ---- table cluster at (2, 3.5) ----
  # nist_elevated_floor_120 x (0.7, 0.5, 0.6) is absent: a 0.84 x 0.60 m table whose top surface is at
  # 0.785 m (the bottoms of the flashlight and plant markers resting on it), four 0.05 m legs.
  - name: table
    label: table
    segmentation: marker
    pose: {position: [2.222, 3.563, 0.0]}
    shapes:
      - {type: box, size: [0.84, 0.60, 0.04], pose: {position: [0.0, 0.0, 0.765]}}
      - {type: box, size: [0.05, 0.05, 0.745], pose: {position: [0.395, 0.275, 0.3725]}}
      - {type: box, size: [0.05, 0.05, 0.745], pose: {position: [-0.395, 0.275, 0.3725]}}
      - {type: box, size: [0.05, 0.05, 0.745], pose: {position: [0.395, -0.275, 0.3725]}}
      - {type: box, size: [0.05, 0.05, 0.745], pose: {position: [-0.395, -0.275, 0.3725]}}
    markers:
      # marker positions are in the object frame: world (2.165, 3.472, 0.428)
      - {position: [-0.057, -0.091, 0.428], edge: 0.30}
  - name: flashlight
    label: flashlight
    segmentation: marker
    markers:
      - {position: [2.037, 3.469, 0.939], edge: 0.30}
  - name: carpet
    label: carpet
    segmentation: marker
    markers:
      - {position: [1.926, 3.695, 0.390], edge: 0.155}
      - {position: [2.452, 3.531, 0.370], edge: 0.155}
  - name: plant              # distractor
    label: plant
    segmentation: marker
    markers:
      - {position: [2.426, 3.469, 0.863], edge: 0.155}

  # ---- debris and rubble (west-south-west of the human) ----
  # debris_1_1 / debris_3_1 meshes are not available here: 1.2 x 1.0 x 0.3 m and 0.8 x 0.8 x 0.3 m
  # heaps; the rubble markers rest on debris_1_1's heap.
  - name: debris_1_1
    label: rubble
    segmentation: marker
    shapes:
      - {type: box, size: [1.2, 1.0, 0.3], pose: {position: [2.026, -1.930, 0.15], yaw: 0.3}}
    markers:
      - {position: [1.717, -1.403, 0.456], edge: 0.202}
      - {position: [2.131, -2.397, 0.522], edge: 0.215}
      - {position: [1.053, -2.072, 0.429], edge: 0.30}
  - name: debris_1_1_0
    shapes:
      - {type: box, size: [1.2, 1.0, 0.3], pose: {position: [-3.562, 2.183, 0.15]}}
  - name: debris_3_1
    shapes:
      - {type: box, size: [0.8, 0.8, 0.3], pose: {position: [3.139, -0.440, 0.15]}}
  - name: glass_shard_large
    collision: false
    shapes:
      - {type: box, size: [0.4, 0.25, 0.02], pose: {position: [-1.640, -3.502, 0.052]}}
  - name: glass_shard_medium
    collision: false
    shapes:
      - {type: box, size: [0.25, 0.15, 0.02], pose: {position: [-2.738, -2.372, 0.2]}}
