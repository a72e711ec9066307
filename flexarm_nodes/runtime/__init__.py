"""Process-level helpers: ROS environment defaults, node main loop, process launching."""
