# Quick model-error Monte Carlo (tests): 6 draws, a small nominal GA.
# flexarm sweep config/sweeps/model_error_small.yaml --out /tmp/model_error_small
kind: model_error
seed: 0
description: model error on piezo_link (6 draws, quick)
draws: 6
frequency_pct: 10
damping: [0.5, 2.0]
payload: [0.0, 0.01]
moves: [quintic, ga]
pzt: true
population: 12
generations: 4
settling: true
