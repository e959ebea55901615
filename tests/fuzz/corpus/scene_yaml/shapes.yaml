name: shapes
description: every shape type
labels: [rubble, helmet]
map_bounds: {min: [-2, -2, -0.5], max: [2, 2, 2]}
target: {label: helmet, objects: [pole]}
objects:
  - name: pole
    label: rubble
    pose: {position: [0, 0, 0], rpy: [0, 0, 0.5]}
    shapes:
      - {type: cylinder, radius: 0.1, length: 1.0, segments: 8}
      - {type: sphere, radius: 0.2, rings: 4, pose: {position: [0, 0, 1], yaw: 1}}
      - {type: plane, size: [1, 1]}
      - {type: mesh, file: missing.obj, scale: 2, fallback_size: [0.1, 0.1, 0.1]}
    markers:
      - {position: [0.3, 0, 0.5], edge: 0.1, yaw: 0.2}
  - name: hidden
    visible: false
    collision: false
    segmentation: object
    shapes:
      - {type: box, size: [0.1, 0.2, 0.3]}
