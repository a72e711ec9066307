# The [DelayKF] section 5.2-5.3 study as one map: input delay h = 0..6 samples x state weight
# Q0 = 1e0..1e12 x control weight R, RMS ratio of the tip acceleration (hybrid law / off),
# 4 s of the two-tone torque each (the settings of `flexarm cascade --only fem`).
# flexarm sweep config/sweeps/delay_map.yaml --out runs/delay_map
kind: delay_map
seed: 0
description: delay x Q0 x R map on fem_link (hybrid law, 4 s runs)
delays: [0, 1, 2, 3, 4, 5, 6]
q0: [1.0, 1.0e+2, 1.0e+4, 1.0e+6, 1.0e+8, 1.0e+10, 1.0e+12]
r: [0.1, 1.0, 10.0, 30.0]
duration: 4.0
settle: 0.5
feedforward: false
