"""flexarm: ROS-free core (models, control, estimation, planning, bag, metrics) and thin nodes."""
__version__ = '0.1.0'
