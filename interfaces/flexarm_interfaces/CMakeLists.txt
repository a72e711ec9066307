# flexarm's own interfaces: the MoveToGoal action. Built by scripts/build_interfaces.sh
# (pip installs) or by colcon next to a full ROS install.
cmake_minimum_required(VERSION 3.8)
project(flexarm_interfaces)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(action_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "action/MoveToGoal.action"
  DEPENDENCIES action_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
