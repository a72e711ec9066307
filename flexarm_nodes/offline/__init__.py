"""Offline trajectory planning (ROS-free): moves planned before they start."""
