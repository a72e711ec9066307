# Quick delay x Q0 map (tests): 2 delays x 2 state weights, 1 s of excitation.
# flexarm sweep config/sweeps/delay_map_small.yaml --out /tmp/delay_small
kind: delay_map
seed: 0
description: delay x Q0 map on fem_link (quick, 1 s runs)
delays: [0, 2]
q0: [1.0e+6, 1.0e+8]
r: [1.0]
duration: 1.0
settle: 0.5
feedforward: false
