# Ablation: stem without the belief weighting (the paper's Phi(D) gains instead). The expected-time
# objective needs the belief's clue part, so it is off here too (stem-no-expected-time isolates it).
base: stem
method: stem-no-belief
gain: {weighting: diffusion}
search: {expected_time: false}
