# Ablation: stem without target sightings (target pixels below the detection threshold are only a
# p_max clue of the priority map).
base: stem
method: stem-no-sightings
search: {target_sightings: false}
