# Quick GA restarts (tests, a first try): 4 seeds of a small GA on piezo_link.
# flexarm sweep config/sweeps/ga_restarts_small.yaml --out /tmp/ga_small
kind: ga_restarts
seed: 0
description: GA restarts on piezo_link (population 12 x 4 generations, quick)
restarts: 4
population: 12
generations: 4
pzt: true
settling: true
