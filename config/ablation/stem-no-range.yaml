# Ablation: stem without the long semantic range (labels only within the 3 m map range).
base: stem
method: stem-no-range
search: {semantic_range_m: 0.0}
