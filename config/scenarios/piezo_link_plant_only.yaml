# piezo_link alone: plant_sim in real time with the stale-command brake holding the arm, so the
# sensor streams can be viewed and recorded before the control nodes exist. Schema:
# flexarm_nodes/scenarios/schema.py (docs/plantnode.md).
name: piezo_link_plant_only
description: piezo_link plant_sim alone (real time), a disturbance pulse at 1 s
robot: piezo_link
duration: 5.0
start:
  q: [0.0]
nodes:
  - node: plant_sim
    params:
      clock_mode: realtime
      sensor_rate: 500.0
      internal_rate: 2000.0
      command_timeout: 0.1
      stale_behavior: brake
disturbances:
  - {at: 1.0, link: link, force: [0.0, 0.0, 0.0], torque: [0.0, 0.0, 0.05]}
metrics: []
