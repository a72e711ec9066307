"""Run metrics and identification from recorded signals, ROS-free (numpy arrays in and out).

- :mod:`.series`: Series (time + named channels) as decoded from a bag.
- :mod:`.modal_id`: natural frequency and damping ratio from free-decay segments.
- :mod:`.run_metrics`: settling time, residual peak, RMS ratio, controllability, solve times.
"""
