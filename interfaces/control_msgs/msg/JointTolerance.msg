# Allowed deviation of one joint from its set-point (as ROS 2 Jazzy control_msgs).
# 0 = unspecified (the server's default applies); -1 = no limit.
string name
float64 position  # rad or m
float64 velocity  # rad/s or m/s
float64 acceleration  # rad/s^2 or m/s^2
