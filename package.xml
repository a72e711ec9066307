<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>flexarm</name>
  <version>0.1.0</version>
  <description>Fast motion of flexible, link-elastic arms without residual vibration: plant simulation, joint velocity control, vibration damping, Kalman estimation, elasticity-aware MPC, MCAP recording.</description>
  <maintainer email="dev@flexarm.invalid">flexarm developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>trajectory_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <!-- every Python runtime dependency of requirements.txt, by its rosdep key -->
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-numba</exec_depend>
  <exec_depend>pinocchio</exec_depend>
  <exec_depend>casadi-pip</exec_depend>
  <exec_depend>python3-filterpy-pip</exec_depend>
  <!-- mcap (with zstandard, for its zstd chunks) has no rosdep key: pip install -r requirements.txt -->
  <!-- foxglove-sdk (`flexarm view`) has no rosdep key either; the key below follows rosdep's
       pip convention (python3-<name>-pip) and needs a rosdep source entry until rosdistro has it -->
  <exec_depend>python3-foxglove-sdk-pip</exec_depend>
  <!-- deap (offline GA-optimised moves) -->
  <exec_depend>python3-deap</exec_depend>
  <!-- dask + distributed (`flexarm sweep --dask`, docs/sweeps.md) -->
  <exec_depend>python3-dask</exec_depend>
  <exec_depend>python3-distributed</exec_depend>
  <exec_depend>python3-threadpoolctl</exec_depend>
  <!-- cvxpy + clarabel (identify-dynamics' pseudo-inertia LMI least squares):
       rosdep's pip convention, like foxglove-sdk above -->
  <exec_depend>python3-cvxpy-pip</exec_depend>
  <exec_depend>python3-clarabel-pip</exec_depend>

  <test_depend>python3-pytest</test_depend>
  <test_depend>mcap-ros2-support</test_depend>
  <test_depend>python3-websockets</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
