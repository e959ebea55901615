# Ablation: stem-paper with the belief weighting.
base: stem-paper
method: stem-paper+belief
gain: {weighting: belief}
