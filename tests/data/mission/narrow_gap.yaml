# Two rooms joined only by a narrow gap (1.0 m wide, full height) in the dividing wall; the target
# lies in the far room. With F_min = 0 every frontier cluster is kept, so STEM finds the gap; the
# few frontier voxels seen through a narrow gap form small clusters that FUEL's F_min = 100 may drop.
name: narrow-gap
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
  - name: dividing_wall       # x = 0.5, from y = -2.05 to 0.75 and from 1.75 to 2.05: gap y in (0.75, 1.75)
    label: wall
    segmentation: marker
    shapes:
      - {type: box, size: [0.1, 2.8, 1.6], pose: {position: [0.5, -0.65, 0.8]}}
      - {type: box, size: [0.1, 0.3, 1.6], pose: {position: [0.5, 1.9, 0.8]}}
  - name: human
    label: human
    target: true
    shapes:
      - {type: box, size: [0.5, 1.2, 0.3], pose: {position: [2.2, -1.0, 0.15]}}
  - name: helmet
    label: helmet
    shapes:
      - {type: box, size: [0.25, 0.25, 0.2], pose: {position: [1.6, 1.3, 0.1]}}
