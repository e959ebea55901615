p_max: 255
target: plant
default_priority: 255
priorities: {}
