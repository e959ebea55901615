# Small test room for the mission integration tests: 6 x 4 x 1.5 m, one inner wall, the target
# (a lying person, segmented as an object) behind the wall, a blood clue next to it.
name: test-room
map_bounds: {min: [-3.2, -2.2, -0.2], max: [3.2, 2.2, 1.6]}
exploration_box: {min: [-3.0, -2.0, 0.0], max: [3.0, 2.0, 1.5]}
start: {position: [-2.2, -1.2, 0.8], yaw: 0.0}
target: {label: human}
objects:
  - name: ground
    label: ground
    segmentation: marker
    shapes:
      - {type: box, size: [6.4, 4.4, 0.05], pose: {position: [0.0, 0.0, -0.025]}}
  - name: walls
    label: wall
    segmentation: marker
    shapes:
      - {type: box, size: [6.4, 0.1, 1.6], pose: {position: [0.0, 2.1, 0.8]}}
      - {type: box, size: [6.4, 0.1, 1.6], pose: {position: [0.0, -2.1, 0.8]}}
      - {type: box, size: [0.1, 4.4, 1.6], pose: {position: [3.1, 0.0, 0.8]}}
      - {type: box, size: [0.1, 4.4, 1.6], pose: {position: [-3.1, 0.0, 0.8]}}
  - name: inner_wall
    label: wall
    segmentation: marker
    shapes:
      - {type: box, size: [0.1, 2.6, 1.6], pose: {position: [0.8, 0.7, 0.8]}}
  - name: human
    label: human
    target: true
    shapes:
      - {type: box, size: [0.5, 1.2, 0.3], pose: {position: [2.2, 1.0, 0.15]}}
  - name: blood
    label: blood
    collision: false
    shapes:
      - {type: box, size: [0.6, 0.6, 0.01], pose: {position: [2.0, -0.3, 0.01]}}
