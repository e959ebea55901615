# Priorities for the priority-image test on tests/data/mission/room.yaml: as the built-in tables,
# but the blood clue below p_max, so that only the target has p_max (a priority image marks the
# target by p_max alone; see docs/ros.md).
p_max: 8
target: human
priorities:
  blood: 7
