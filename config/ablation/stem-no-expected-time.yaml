# Ablation: stem without the expected-time route objective (WMLP over the belief gains, no weight
# on the end of the route).
base: stem
method: stem-no-expected-time
search: {expected_time: false}
