# Ablation: stem-paper with the 6 m semantic range.
base: stem-paper
method: stem-paper+range
search: {semantic_range_m: 6.0}
