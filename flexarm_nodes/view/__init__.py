"""Live view in Foxglove without rosbridge, ROS-free: a Foxglove WebSocket server relaying
the graph's topics (CDR bytes untouched, ros2msg schemas). See :mod:`.relay`."""
