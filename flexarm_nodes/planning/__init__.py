"""Online motion planning (ROS-free): the elasticity-aware MPC of [EAMPC] §3.

- :mod:`.settings`: :class:`MpcSettings` (Table 1 defaults, one docstring per field)
- :mod:`.controllability`: symbolic forward kinematics, geometric metric f_ji = |z_j·n_i|
  (eq. 9, smoothed as eq. 20) and the model-based metric from the linearised dynamics
- :mod:`.mpc`: :class:`MpcPlanner` (setup once, warm-started ``step(x0)`` → :class:`MpcResult`)
- :mod:`.goal`: goal validation shared by the node and the ``flexarm goal`` command
- :mod:`.closed_loop`: closed-loop runs with an ideal inner loop (Table 2 experiments)
"""
