# Ablation: stem without the search-aware termination (no I_min 0 fallback).
base: stem
method: stem-no-fallback
search: {fallback_to_any_gain: false}
