generator: {type: cave-gen, seed: 3}
name: gen
start: {position: [0, 0, 1], yaw: 0.5}
