# Ablation: stem-paper with the search-aware termination.
base: stem-paper
method: stem-paper+fallback
search: {fallback_to_any_gain: true}
