# [Liang2024] §4.2 over DDS: ind6 in real time at P1 (pose p1) with the velocity controller,
# ready for the line P1 -> P2 at 200 mm/s, original or collocation-optimised, sent by
# `flexarm execute` (docs/collocation.md, "Over DDS"). Schema:
# flexarm_nodes/scenarios/schema.py (docs/plantnode.md). Run, in two shells:
#   flexarm bringup ind6_line_collocation
#   flexarm plan line --robot ind6 --from 0 0.3673 1.0534 0 0.1501 0 --to-point 1317 0 294 --out line.yaml
#   flexarm plan collocation --robot ind6 --original line.yaml --out col.yaml
#   flexarm execute col.yaml --record col_bag && flexarm report col_bag
name: ind6_line_collocation
description: "[Liang2024] line P1 -> P2 on ind6: plant_sim (real time) and velocity_controller at P1, for `flexarm execute` of the line or its collocation re-plan"
robot: ind6
duration: 0.0
start:
  q: [0.0, 0.3673, 1.0534, 0.0, 0.1501, 0.0]
nodes:
  - node: plant_sim
    params:
      clock_mode: realtime
      sensor_rate: 500.0
      internal_rate: 2000.0
  - node: velocity_controller
    params: {}
metrics: []
