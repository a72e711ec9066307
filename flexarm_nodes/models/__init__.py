"""Plant models of flexible arms (ROS-free): robot specs, physics, sensors."""
