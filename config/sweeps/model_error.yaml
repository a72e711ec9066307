# Monte Carlo over the plant's error on piezo_link: every elastic frequency +-10 %, modal
# damping x 0.5..2, a tip payload of 0..10 g; the quintic and the GA move of the nominal
# model ([OptPZT] GA 50 x 60, PZT feedback on) run on each mismatched plant.
# flexarm sweep config/sweeps/model_error.yaml --out runs/model_error
kind: model_error
seed: 0
description: model error on piezo_link (200 draws, +-10 % frequency, 0..10 g payload)
draws: 200
frequency_pct: 10
damping: [0.5, 2.0]
payload: [0.0, 0.01]
moves: [quintic, ga]
pzt: true
population: 50
generations: 60
settling: true
