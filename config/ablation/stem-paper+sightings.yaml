# Ablation: stem-paper with target sightings (a look from close by at target pixels below the
# detection threshold, with the belief 0.9 of the whole search).
base: stem-paper
method: stem-paper+sightings
search: {target_sightings: true}
