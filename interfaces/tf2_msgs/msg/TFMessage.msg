# A batch of transforms, as published on /tf and /tf_static (field for field as ROS 2 Jazzy tf2_msgs).
geometry_msgs/TransformStamped[] transforms
