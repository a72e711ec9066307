# [EAMPC] Table 2 experiment 3, conventional MPC (beta = 0): tudora3 in lockstep with the full
# cascade (plant_sim, velocity_controller, vibration_damping strain_feedback with Table 1's
# gains k_11 = 0.0022, k_32 = -0.0075 rad/s/µε, mpc_planner). Schema:
# flexarm_nodes/scenarios/schema.py (docs/plantnode.md). Run:
#   flexarm bringup tudora_exp3_conventional --record --until-reached
# The beta of any scenario can be overridden: --param mpc_planner.beta=0
name: tudora_exp3_conventional
description: "[EAMPC] experiment 3 (conventional MPC (beta = 0)); joint 1 from -pi/2 to pi/2 starting at q2 = -pi/2 (plane 1 uncontrollable), plane 1 hit by an initial 50 µε deflection"
robot: tudora3
duration: 600.0
start:
  q: [-1.570796, -1.570796, 1.570796]
  elastic: [0.002128, 0.002128, 0.002128, 0.002128, 0.002128, 0.018865, 0.013971, 0.009478, 0.005387, 0.001696]
nodes:
  - node: plant_sim
    params:
      clock_mode: lockstep
      sensor_rate: 500.0
      internal_rate: 2000.0
      marker_rate: 0.0
      lockstep_inputs: [motor_effort]
  - node: vibration_damping
    params:
      law: strain_feedback
      strain_gains: [0.0022, 0.0, 0.0, 0.0, 0.0, -0.0075]
  - node: velocity_controller
    params:
      lockstep: true
      wait_for_damping: true
      reference_period: 0.05
  - node: mpc_planner
    params:
      lockstep: true
      beta: 0.0
goals:
  - {at: 0.0, q: [1.570796, -1.570796, 1.570796]}
metrics: [time_to_reach, f11_peak, settling_time, rms_ratio]
