# Ablation: stem without the belief weighting (the paper's Phi(D) gains instead).
base: stem
method: stem-no-belief
gain: {weighting: diffusion}
