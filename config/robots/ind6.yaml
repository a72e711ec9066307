# ind6: a six-axis serial industrial arm of the 12 kg payload class (~1.44 m reach to the
# wrist centre), joint-elastic: each joint a motor coupled through a torsional spring–damper
# to its link (docs/ind6.md; flexible-joint model, models/elastic_joint.py). Kinematics,
# masses, inertias, gears and rotors are plausible values for this class, not one vendor's
# data sheet (docs/ind6.md, "Data and choices"); the friction is [Liang2024] Table 3 (the
# 14 kg T12B); the stiffnesses put the first modes at the test pose near 8 Hz, the
# frequency [Liang2024] designs its ZV shaper for (`flexarm robots ind6` prints them).
name: ind6
model: elastic_joint
description: >-
  Six revolute joints: base yaw (joint1), shoulder and elbow pitch (joint2, joint3), forearm
  roll (joint4), wrist pitch (joint5), flange roll (joint6); 12 kg payload 80 mm out of the
  flange; joint elasticity (harmonic/RV gear + shaft) and piecewise friction per joint; an
  IMU at the flange.
gravity: [0.0, 0.0, -9.81]          # m/s², world frame (z up)
base: {xyz: [0.0, 0.0, 0.0], rpy: [0.0, 0.0, 0.0]}
integration:
  step: 0.0005                      # s, the plant's step (RK4 substeps inside as needed)
# At q = 0 the upper arm points up, the forearm forward (+x) and the flange along +x.
# Motor angles reported by the plant are rad at the link side of the gear (θ_m / gear).
# friction: [Liang2024] eq. 3 on the motor side, Table 3 values (N·m, N·m·s/rad at the
# joint; regime 2 from where the two lines meet, ≈ 0.6 rad/s; joints 2, 3: one regime);
# stick_speed 0.02 rad/s is flexarm's sticking zone (docs/ind6.md, Model).
joints:
  - name: joint1                    # base yaw
    xyz: [0.0, 0.0, 0.20]
    axis: [0.0, 0.0, 1.0]
    limits: {position: [-2.97, 2.97], velocity: 2.7}         # rad, rad/s
    planner_limits: {velocity: 1.5, acceleration: 3.0}
    actuator: {gear: 147.0, rotor_inertia: 3.0e-4, torque_limit: 500.0}   # kg·m², N·m
    elasticity: {stiffness: 1.2e+5, damping: 240.0}            # N·m/rad, N·m·s/rad
    friction: {coulomb: [26.457, 70.107], viscous: [123.382, 51.442], stick_speed: 0.02}
    link:
      name: turret
      type: rigid
      body: {mass: 40.0, com: [0.05, 0.0, 0.15], inertia: [1.0, 1.2, 0.9, 0, 0, 0]}
      end: {xyz: [0.15, 0.0, 0.25]}                           # shoulder 0.45 m up, 0.15 m out
  - name: joint2                    # shoulder pitch
    axis: [0.0, 1.0, 0.0]
    limits: {position: [-1.9, 2.4], velocity: 2.7}
    planner_limits: {velocity: 1.5, acceleration: 3.0}
    actuator: {gear: 153.0, rotor_inertia: 3.0e-4, torque_limit: 700.0}
    elasticity: {stiffness: 1.5e+5, damping: 235.0}
    friction: {coulomb: [32.308, 0.0], viscous: [41.718, 0.0], stick_speed: 0.02}
    link:
      name: upper_arm
      type: rigid
      body: {mass: 20.0, com: [0.0, 0.0, 0.30], inertia: [0.75, 0.75, 0.08, 0, 0, 0]}
      end: {xyz: [0.0, 0.0, 0.62]}                            # upper arm 0.62 m
  - name: joint3                    # elbow pitch
    axis: [0.0, 1.0, 0.0]
    limits: {position: [-2.5, 2.9], velocity: 2.9}
    planner_limits: {velocity: 1.5, acceleration: 3.0}
    actuator: {gear: 120.0, rotor_inertia: 1.3e-4, torque_limit: 300.0}
    elasticity: {stiffness: 1.0e+5, damping: 102.0}
    friction: {coulomb: [32.500, 0.0], viscous: [35.108, 0.0], stick_speed: 0.02}
    link:
      name: elbow
      type: rigid
      body: {mass: 12.0, com: [0.08, 0.0, 0.10], inertia: [0.15, 0.20, 0.15, 0, 0, 0]}
      end: {xyz: [0.20, 0.0, 0.12]}                           # forearm axis 0.12 m above
  - name: joint4                    # forearm roll
    axis: [1.0, 0.0, 0.0]
    limits: {position: [-3.05, 3.05], velocity: 5.5}
    planner_limits: {velocity: 3.0, acceleration: 6.0}
    actuator: {gear: 80.0, rotor_inertia: 4.5e-5, torque_limit: 80.0}
    elasticity: {stiffness: 2.0e+4, damping: 8.0}
    friction: {coulomb: [8.969, 33.791], viscous: [65.267, 24.356], stick_speed: 0.02}
    link:
      name: forearm
      type: rigid
      body: {mass: 6.0, com: [0.25, 0.0, 0.0], inertia: [0.02, 0.15, 0.15, 0, 0, 0]}
      end: {xyz: [0.46, 0.0, 0.0]}                            # wrist centre 0.66 m out
  - name: joint5                    # wrist pitch
    axis: [0.0, 1.0, 0.0]
    limits: {position: [-2.09, 2.09], velocity: 5.5}
    planner_limits: {velocity: 3.0, acceleration: 6.0}
    actuator: {gear: 90.0, rotor_inertia: 4.5e-5, torque_limit: 80.0}
    elasticity: {stiffness: 2.0e+4, damping: 9.5}
    friction: {coulomb: [3.546, 10.961], viscous: [15.213, 2.692], stick_speed: 0.02}
    link:
      name: wrist
      type: rigid
      body: {mass: 2.5, com: [0.03, 0.0, 0.0], inertia: [0.004, 0.006, 0.006, 0, 0, 0]}
      end: {xyz: [0.10, 0.0, 0.0]}                            # flange 0.10 m past the wrist
  - name: joint6                    # flange roll
    axis: [1.0, 0.0, 0.0]
    limits: {position: [-3.1, 3.1], velocity: 8.0}
    planner_limits: {velocity: 4.0, acceleration: 8.0}
    actuator: {gear: 60.0, rotor_inertia: 2.0e-5, torque_limit: 40.0}
    elasticity: {stiffness: 1.0e+4, damping: 2.0}
    friction: {coulomb: [2.277, 7.442], viscous: [9.032, 1.713], stick_speed: 0.02}
    link:
      name: flange
      type: rigid
      body: {mass: 0.5, com: [0.01, 0.0, 0.0], inertia: [5.0e-4, 3.0e-4, 3.0e-4, 0, 0, 0]}
# the rated payload, a 12 kg tool whose centre of mass is 80 mm out of the flange
payload: {mass: 12.0, com: [0.08, 0.0, 0.0], inertia: [0.04, 0.05, 0.05, 0, 0, 0]}
# Named poses (motor angles [rad]; `flexarm robots ind6` prints the modes at each). p1 and
# test put the flange at [Liang2024]'s P1 = (590, 0, 294) mm and P2 = (1317, 0, 294) mm, tool
# axis (flange x) pointing down: the start and the stop of its residual-vibration line,
# where the stop's vibration is measured (docs/ind6.md gives the IK that found them).
poses:
  p1: [0.0, 0.3673, 1.0534, 0.0, 0.1501, 0.0]
  test: [0.0, 1.1607, -0.5119, 0.0, 0.922, 0.0]
test_pose: test
sensors:
  accelerometer:                    # the flange IMU (specific force; angular velocity too)
    name: flange_imu
    link: flange
    xyz: [0.0, 0.0, 0.0]
    noise_std: 0.02                 # m/s²
    saturation: 78.5                # m/s² (±8 g)
