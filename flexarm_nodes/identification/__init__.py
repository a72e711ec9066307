"""Dynamic identification of a rigid serial arm (ROS-free; docs/identification.md).

Regressor (pinocchio + [Liang2024] eq. 3 friction), base parameters, ordinary and
physically consistent least squares, Fourier excitation trajectories and the identified
model file the planners read.
"""
