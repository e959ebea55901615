p_max: 8
target: human
default_priority: 2
priorities:
  helmet: 5
  blood: 8   # clue
  human: 8
  rubble: 1
