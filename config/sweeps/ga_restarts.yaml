# The [OptPZT] GA (population 50 x 60 generations, PZT feedback in the loop) from 16 seeds:
# how much the optimised move depends on the GA's seed (docs/sweeps.md).
# flexarm sweep config/sweeps/ga_restarts.yaml --out runs/ga_restarts
kind: ga_restarts
seed: 0
description: GA restarts on piezo_link (population 50 x 60 generations, 16 seeds)
restarts: 16
population: 50
generations: 60
pzt: true
settling: true
