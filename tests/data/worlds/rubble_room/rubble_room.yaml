# The rubble_room Gazebo world as a self-contained stem scene: where its models are, how its
# links are labelled, and the episode (map, box, start, target).
name: rubble_room
include: rubble_room.sdf
search_path: models          # the absolute /home/alice/gazebo_models/... URIs are found here
label_map: labels.yaml
map_bounds: {min: [-3.3, -2.7, -0.2], max: [3.3, 2.7, 1.7]}
exploration_box: {min: [-3.1, -2.5, 0.0], max: [3.1, 2.5, 1.5]}
start: {position: [-2.3, -1.9, 0.8], yaw: 0.6}
target: {label: human}
