# piezo_link — one flexible aluminium strip on a servo hub with a collocated PZT pair and a
# root strain gauge ([OptPZT]; docs/architecture.md, Robots). Schema: docs/linear.md. Units SI unless noted.
name: piezo_link
model: assumed_modes
description: >-
  Hub-driven aluminium strip 650 x 30 x 2 mm, PZT-5A pair 50 x 30 x 0.5 mm at 10-60 mm,
  root strain gauge; assumed-mode (Rayleigh-Ritz) model, modal damping 0.023.
joint:
  name: hub
  damping: 0.0            # N·m·s/rad, viscous joint friction (servo in speed mode hides it)
  stops:                  # hard end stops of the hub (null: none)
    position: [-3.0, 3.0] # rad, [min, max] (±172°)
    stiffness: 1200.0     # N·m/rad: contact at 50 Hz on the 0.012 kg·m² hub side (a
                          # twentieth of the 1 kHz Nyquist rate of the 0.5 ms internal step);
                          # 28 mrad penetration when pushed at the full 34 N·m
    damping: 4.0          # N·m·s/rad: contact damping ratio ≈ 0.5 on the hub side
hub:
  inertia: 2.0e-3         # kg·m², coupling + clamp on the gear output
  radius: 0.0             # m, axis to clamp (link clamped at the shaft)
actuator:                 # Yaskawa SGMAH-01 (100 W) + Harmonic Drive CSF-17-50
  gear_ratio: 50
  rotor_inertia: 4.0e-6   # kg·m² motor side; reflected N² J = 0.01 kg·m²
  torque_limit: 34.0      # N·m at the joint (CSF-17-50 repeated peak torque)
  no_load_speed: 10.5     # rad/s at the joint: 5000 rpm motor maximum / 50 (torque falls
                          # linearly from torque_limit at rest to 0 here)
link:
  name: link
  length: 0.65            # m
  width: 0.030            # m
  thickness: 0.002        # m
  modulus: 7.0e+10        # Pa (aluminium)
  density: 2700           # kg/m³
  damping_ratio: 0.023    # modal, every retained mode
  n_basis: 12             # clamped-free basis functions in the Rayleigh-Ritz problem
  n_modes: 3              # retained modes (elastic coordinates)
  tip_mass: 0.0           # kg
  tip_inertia: 0.0        # kg·m²
pzt:
  - name: pzt
    start: 0.010          # m from the clamp
    length: 0.050         # m
    width: 0.030          # m
    thickness: 0.0005     # m, each patch
    modulus: 6.1e+10      # Pa (PZT-5A, E_p)
    density: 7750         # kg/m³ (PZT-5A)
    d31: -1.71e-10        # m/V
    voltage_limit: 150    # V
    # Patch mass and stiffness left out: with them the first mode moves from 3.89 Hz to
    # 4.40 Hz, away from the 3.9 Hz [OptPZT] identified on the real strip.
    structure: false
gauges:
  - name: root_gauge
    position: 0.005       # m: centre of the free 10 mm between the clamp and the patch
    gain: 1.0             # reported in µε
    offset: 0.0           # µε
    noise_std: 0.05       # µε (≈ 5 mV after the 0.1 V/µε amplifier)
    quantization: 0.00305 # µε: 16-bit A/D over ±10 V = 0.305 mV
    saturation: 100.0     # µε: 0.1 V/µε into a ±10 V converter
accelerometer: null       # none on this robot
gravity: 9.81             # m/s², normal to the bending plane (no static strain)
