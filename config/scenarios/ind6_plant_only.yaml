# ind6 alone: plant_sim in real time with the stale-command brake holding the arm at the
# test pose (docs/ind6.md), so the flange IMU and joint streams can be viewed and recorded
# before the control nodes run. Schema: flexarm_nodes/scenarios/schema.py (docs/plantnode.md).
name: ind6_plant_only
description: ind6 plant_sim alone (real time) at the test pose, a flange push at 1 s
robot: ind6
duration: 5.0
start:
  q: [0.0, 1.1607, -0.5119, 0.0, 0.922, 0.0]
nodes:
  - node: plant_sim
    params:
      clock_mode: realtime
      sensor_rate: 500.0
      internal_rate: 2000.0
      command_timeout: 0.1
      stale_behavior: brake
disturbances:
  - {at: 1.0, link: flange, force: [0.0, 0.0, -50.0], torque: [0.0, 0.0, 0.0]}
metrics: []
