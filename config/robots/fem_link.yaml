# fem_link — single flexible link with variable section, FEM + IIRS ([DelayKF]; docs/architecture.md, Robots).
# [DelayKF]'s parameter tables were lost in extraction: the values below are plausible
# choices for a laboratory aluminium link of that layout. Schema: docs/linear.md. SI units.
name: fem_link
model: fem
description: >-
  Aluminium link: mounting base 100 x 30 x 6 mm carrying an embedded PZT pair (5 elements),
  follow-up link 750 x 30 x 3 mm (15 elements), tip accelerometer as payload; full 40-DOF
  model (+ hub) reduced by IIRS to 4 DOF (PZT nodes and tip).
joint:
  name: hub
  damping: 0.0            # N·m·s/rad
  stops:                  # hard end stops of the hub (null: none)
    position: [-3.0, 3.0] # rad, [min, max] (±172°)
    stiffness: 1500.0     # N·m/rad: contact at 50 Hz on the 0.015 kg·m² hub side (a
                          # twentieth of the 1 kHz Nyquist rate of the 0.5 ms internal step);
                          # 20 mrad penetration when pushed at the full 30 N·m
    damping: 5.0          # N·m·s/rad: contact damping ratio ≈ 0.5 on the hub side
hub:
  inertia: 5.0e-3         # kg·m², hub + coupling on the gear output
  radius: 0.02            # m, axis to the clamp of the mounting base
actuator:
  gear_ratio: 50
  rotor_inertia: 4.0e-6   # kg·m², motor side (reflected: 0.01 kg·m²)
  torque_limit: 30.0      # N·m at the joint
  no_load_speed: 10.5     # rad/s at the joint: 5000 rpm motor maximum / 50 (torque falls
                          # linearly from torque_limit at rest to 0 here)
link:
  name: link
  sections:               # from the clamp outwards; each run of equal elements
    - name: mounting_base
      elements: 5
      length: 0.10        # m (20 mm elements)
      width: 0.030        # m
      thickness: 0.006    # m
      modulus: 7.0e+10    # Pa (aluminium)
      density: 2700       # kg/m³
    - name: follow_up
      elements: 15
      length: 0.75        # m (50 mm elements)
      width: 0.030
      thickness: 0.003
      modulus: 7.0e+10
      density: 2700
  damping:
    zeta: [0.01, 0.01]    # Rayleigh damping: ratios at the first two clamped modes
  payload:                # the tip accelerometer with its magnetic mount
    mass: 0.030           # kg
    inertia: 2.0e-6       # kg·m² about the vertical axis
  report_modes: 3         # natural_frequencies() reports this many
pzt:
  - name: pzt
    start_node: 1         # the pair spans nodes 1..4 of the base (x = 20..80 mm)
    end_node: 4
    width: 0.030          # m
    thickness: 0.0005     # m, each patch
    modulus: 6.1e+10      # Pa (PZT-5A)
    density: 7750         # kg/m³
    d31: -1.71e-10        # m/V
    voltage_limit: 150    # V
    structure: true       # embedded in the base: its mass and stiffness are part of it
reduction:                # IIRS masters (default: PZT node slopes + tip deflection/slope)
  masters:
    - {node: 1, dof: slope}
    - {node: 4, dof: slope}
    - {node: 20, dof: deflection}
    - {node: 20, dof: slope}
  max_iterations: 100
  tolerance: 1.0e-10      # relative change of the reduced eigenvalues
gauges:
  - name: root_gauge
    position: 0.11        # m: on the follow-up link, just past the base
    noise_std: 0.05       # µε
    quantization: 0.00305 # µε
    saturation: 100.0     # µε
accelerometer:
  frame: tip_accel
  noise_std: 0.02         # m/s² (≈ 2 mg rms)
  quantization: 0.0       # m/s²
  saturation: 490.0       # m/s² (±50 g)
gravity: 9.81             # m/s², normal to the bending plane
