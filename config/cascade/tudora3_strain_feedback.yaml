# inner_cascade params file: vibration_damping (strain feedback, [EAMPC] Table 1 gains) and
# velocity_controller for tudora3, composed in one process (docs/safety.md, Headroom):
#   .venv/bin/inner_cascade --nodes vibration_damping,velocity_controller \
#       --ros-args -r __ns:=/flexarm --params-file config/cascade/tudora3_strain_feedback.yaml
/flexarm/vibration_damping:
  ros__parameters:
    robot: tudora3
    law: strain_feedback
    strain_gains: [0.0022, 0.0, 0.0, 0.0, 0.0, -0.0075]
/flexarm/velocity_controller:
  ros__parameters:
    robot: tudora3
