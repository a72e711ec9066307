# tudora3: 3-DOF arm with two elastic links whose vibration planes are orthogonal ([EAMPC];
# docs/architecture.md, Robots). Finite-segment model: each elastic link is a chain of rigid segments joined by
# passive spring-damper joints (field reference and measured frequencies: docs/tudora.md).
name: tudora3
model: finite_segment
description: >-
  Yaw (joint1), shoulder pitch (joint2), upper arm 0.5 m bending sideways (plane 1, about
  joint2's normal), elbow pitch (joint3), forearm 0.5 m bending in the pitch plane (plane 2),
  0.3 kg payload with tip accelerometer; strain gauges at both elastic link roots.
gravity: [0.0, 0.0, -9.81]          # m/s², world frame (z up)
base: {xyz: [0.0, 0.0, 0.0], rpy: [0.0, 0.0, 0.0]}
integration:
  step: 0.0005                      # s, fixed internal step (<= 0.5 ms, i.e. >= 2 kHz)
damping_reference: [0.0, 0.0, 0.0]  # rad, configuration where each link's first mode gets ζ
joints:
  - name: joint1                    # yaw, vertical axis
    xyz: [0.0, 0.0, 0.10]
    axis: [0.0, 0.0, 1.0]
    limits: {position: [-3.0, 3.0], velocity: 2.0}            # rad, rad/s (physical)
    planner_limits: {velocity: 0.5, acceleration: 1.0}       # [EAMPC] Table 1
    # hard stops at limits.position: contact at 50 Hz on the 0.307 kg·m² the joint shows at
    # high frequency (ζ ≈ 0.5); 2 mrad penetration at the full 60 N·m
    stops: {stiffness: 30000.0, damping: 100.0}              # N·m/rad, N·m·s/rad
    actuator: {gear: 100.0, rotor_inertia: 3.0e-5, torque_limit: 60.0, viscous_friction: 0.0,
               no_load_speed: 2.0}                           # rad/s = limits.velocity
    link:
      name: turret                  # rigid column carrying the shoulder motor
      type: rigid
      body: {mass: 2.5, com: [0.0, 0.0, 0.10], inertia: [0.012, 0.012, 0.006, 0, 0, 0]}
      end: {xyz: [0.0, 0.0, 0.20]}
  - name: joint2                    # shoulder pitch, horizontal axis
    axis: [0.0, 1.0, 0.0]
    limits: {position: [-4.0, 0.8], velocity: 2.0}
    planner_limits: {velocity: 0.5, acceleration: 1.0}
    stops: {stiffness: 50000.0, damping: 160.0}              # 50 Hz on 0.541 kg·m², ζ ≈ 0.5
    actuator: {gear: 100.0, rotor_inertia: 3.0e-5, torque_limit: 60.0, viscous_friction: 0.0,
               no_load_speed: 2.0}
    link:
      name: upper_arm               # elastic link 1: bends sideways (about local z)
      type: elastic
      body: {mass: 0.30, com: [0.02, 0.0, 0.0], inertia: [2.0e-4, 3.0e-4, 3.0e-4, 0, 0, 0]}
      elastic:
        length: 0.5
        bending_axis: [0.0, 0.0, 1.0]      # ⟂ link axis x and ⟂ joint2 axis y
        material: {modulus: 7.0e+10, density: 2700.0}     # aluminium
        section: {shape: rectangle, width: 0.06, thickness: 0.0047}  # thickness ∥ local y
        segments: 5
        damping_ratio: 0.01
      tip:                                 # elbow motor + housing
        mass: 0.8
        com: [0.0, 0.0, 0.0]
        inertia: [6.0e-4, 6.0e-4, 6.0e-4, 0, 0, 0]
  - name: joint3                    # elbow pitch, parallel to joint2
    axis: [0.0, 1.0, 0.0]
    limits: {position: [-2.6, 2.6], velocity: 2.0}
    planner_limits: {velocity: 0.5, acceleration: 1.0}
    stops: {stiffness: 10000.0, damping: 30.0}               # 50 Hz on 0.100 kg·m², ζ ≈ 0.5
    actuator: {gear: 100.0, rotor_inertia: 1.0e-5, torque_limit: 20.0, viscous_friction: 0.0,
               no_load_speed: 2.0}
    link:
      name: forearm                 # elastic link 2: bends in the pitch plane (about local y)
      type: elastic
      elastic:
        length: 0.5
        bending_axis: [0.0, 1.0, 0.0]      # ∥ joint3
        material: {modulus: 7.0e+10, density: 2700.0}
        section: {shape: rectangle, width: 0.04, thickness: 0.00337}  # thickness ∥ local z
        segments: 5
        damping_ratio: 0.01
      tip:                                 # 0.3 kg payload (accelerometer included)
        mass: 0.3
        com: [0.0, 0.0, 0.0]
        inertia: [1.0e-4, 1.0e-4, 1.0e-4, 0, 0, 0]
sensors:
  strain_gauges:
    - {name: gauge1, link: upper_arm, noise_std: 0.5, saturation: 2000.0}   # µε
    # gauge2 on the face compressed by positive bending (sign -1), so [EAMPC] Table 1's
    # strain-feedback gains k_11 = 0.0022, k_32 = -0.0075 rad/s/µε damp both planes as given
    - {name: gauge2, link: forearm, sign: -1, noise_std: 0.5, saturation: 2000.0}
  accelerometer:
    name: tip_accel
    link: forearm                   # at the tip (position defaults to the link length)
    noise_std: 0.05                 # m/s²
    saturation: 160.0               # m/s² (±16 g)
