"""Topic names, message types and QoS classes of the flexarm graph (docs/architecture.md,
Wire contract).

Names are relative: nodes run in a namespace (``/flexarm`` by default), so a second arm is a
second namespace. Use :func:`topic` to look a topic up by key; nothing else in flexarm spells a
topic name.

QoS classes (see :mod:`flexarm_msgs_py.qos`):

``stream``
    control-loop streams (sensors, commands, estimates): RELIABLE, KEEP_LAST 1000, VOLATILE.
    Reliable so that lockstep simulation never loses a step; depth 1000 (2 s at 500 Hz) so
    bursts at 2 kHz, or a subscriber starved for a moment on a loaded machine (the recorder),
    lose nothing (depth 10 loses bursts at 2 kHz).
``event``
    operator commands (goal, trajectory, disturbance): RELIABLE, KEEP_LAST 10, VOLATILE.
``latched``
    robot_description: RELIABLE, KEEP_LAST 1, TRANSIENT_LOCAL.
``status``
    flexarm's own status stream: RELIABLE, KEEP_LAST 50, VOLATILE.
``diagnostics``
    ``/diagnostics`` as diagnostic_updater publishes it (depth 1): RELIABLE, KEEP_LAST 1,
    VOLATILE.
``view``
    visualisation (markers, planned trajectory): BEST_EFFORT, KEEP_LAST 5.
``clock``
    /clock: RELIABLE, KEEP_LAST 1000 (rclpy's best-effort clock subscription accepts it).
``tf``
    /tf: RELIABLE, KEEP_LAST 100, VOLATILE (tf2_ros' dynamic broadcaster/listener QoS).
``tf_static``
    /tf_static: RELIABLE, KEEP_LAST 1, TRANSIENT_LOCAL (tf2_ros' static QoS: a late listener
    still gets the fixed frames).
"""
from __future__ import annotations

from dataclasses import dataclass

from flexarm_msgs_py.errors import UnknownTopicError

DEFAULT_NAMESPACE = '/flexarm'


@dataclass(frozen=True)
class TopicSpec:
    """One topic of the contract.

    name: relative topic name (absolute only for ``/clock``).
    type: ROS interface name, ``pkg/msg/Type``.
    qos: QoS class key (see module docstring).
    unit: what the payload means, with units.
    """

    key: str
    name: str
    type: str
    qos: str
    unit: str

    @property
    def module_class(self) -> tuple[str, str]:
        """(python module, class name), e.g. ('sensor_msgs.msg', 'JointState')."""
        pkg, _, cls = self.type.split('/')
        return f'{pkg}.msg', cls

    def msg_class(self):
        """The rclpy message class (imports the message package)."""
        import importlib

        mod, cls = self.module_class
        return getattr(importlib.import_module(mod), cls)


_SPECS = (
    TopicSpec('joint_states', 'joint_states', 'sensor_msgs/msg/JointState', 'stream',
              'position [rad], velocity [rad/s], effort = applied joint torque [N·m]'),
    TopicSpec('strain', 'strain', 'sensor_msgs/msg/JointState', 'stream',
              'name = gauge ids; position = measured strain [µε]'),
    TopicSpec('tip_accel', 'tip_accel', 'sensor_msgs/msg/Imu', 'stream',
              'linear_acceleration [m/s²] in the sensor frame (specific force); '
              'orientation_covariance[0] = -1'),
    TopicSpec('motor_effort', 'motor_effort', 'sensor_msgs/msg/JointState', 'stream',
              'effort = motor torque command [N·m]'),
    TopicSpec('velocity_reference', 'velocity_reference', 'sensor_msgs/msg/JointState',
              'stream', 'velocity = μ [rad/s]'),
    TopicSpec('velocity_commands', 'velocity_controller/commands',
              'std_msgs/msg/Float64MultiArray', 'stream',
              'data = μ [rad/s] in joint order (ros2_control JointGroupVelocityController)'),
    TopicSpec('damping_velocity', 'damping_velocity', 'sensor_msgs/msg/JointState', 'stream',
              'velocity = ξ [rad/s]'),
    TopicSpec('pzt_voltage', 'pzt_voltage', 'sensor_msgs/msg/JointState', 'stream',
              'name = PZT ids; effort = voltage [V]'),
    TopicSpec('estimate', 'estimate', 'sensor_msgs/msg/JointState', 'stream',
              'name = modal coordinates then disturbances; position/velocity = modal '
              'displacement/velocity; effort = estimated disturbance torque [N·m]'),
    TopicSpec('goal', 'goal', 'sensor_msgs/msg/JointState', 'event',
              'position = target joint configuration [rad]; names optional'),
    TopicSpec('trajectory_command', 'trajectory_command',
              'trajectory_msgs/msg/JointTrajectory', 'event',
              'timed joint trajectory: positions [rad], velocities [rad/s], '
              'accelerations [rad/s²]'),
    TopicSpec('planned_trajectory', 'planned_trajectory',
              'trajectory_msgs/msg/JointTrajectory', 'view',
              'current optimal x_0..x_K [rad] and u_k [rad/s]'),
    TopicSpec('disturbance', 'disturbance', 'geometry_msgs/msg/WrenchStamped', 'event',
              'force [N] / torque [N·m] pulse on link header.frame_id, expressed in the '
              'world frame'),
    TopicSpec('status', 'status', 'diagnostic_msgs/msg/DiagnosticArray', 'status',
              'health, events, timings'),
    TopicSpec('diagnostics', '/diagnostics', 'diagnostic_msgs/msg/DiagnosticArray',
              'diagnostics', "one DiagnosticStatus per node: name '<node>: health', "
              'hardware_id = robot, level, key/values'),
    TopicSpec('arm_markers', 'arm_markers', 'visualization_msgs/msg/MarkerArray', 'view',
              'the deflected arm [m], deflection exaggerated by a parameter'),
    TopicSpec('robot_description', 'robot_description', 'std_msgs/msg/String', 'latched',
              'URDF of the arm'),
    TopicSpec('joint_states_full', 'joint_states_full', 'sensor_msgs/msg/JointState',
              'stream', 'every movable joint of robot_description, the elastic (passive) '
              'joints included: position [rad], velocity [rad/s]; at tf_rate (for '
              'robot_state_publisher: remap its joint_states here)'),
    TopicSpec('tf', '/tf', 'tf2_msgs/msg/TFMessage', 'tf',
              'link frames of the deflected arm [m], at tf_rate (sim time)'),
    TopicSpec('tf_static', '/tf_static', 'tf2_msgs/msg/TFMessage', 'tf_static',
              'fixed frames: world -> base_link, tip and sensor frames [m]'),
    TopicSpec('clock', '/clock', 'rosgraph_msgs/msg/Clock', 'clock', 'simulated time [s]'),
)

TOPICS: dict[str, TopicSpec] = {spec.key: spec for spec in _SPECS}


@dataclass(frozen=True)
class ActionSpec:
    """One action of the contract: key, relative name, ROS interface ``pkg/action/Type``,
    what it does (rclpy's default action QoS)."""

    key: str
    name: str
    type: str
    unit: str

    def action_class(self):
        """The rclpy action class (imports the interface package)."""
        import importlib

        pkg, _, cls = self.type.split('/')
        return getattr(importlib.import_module(f'{pkg}.action'), cls)


_ACTION_SPECS = (
    # ros2_control's name: /<controller>/follow_joint_trajectory (MoveIt's action_ns)
    ActionSpec('follow_joint_trajectory', 'velocity_controller/follow_joint_trajectory',
               'control_msgs/action/FollowJointTrajectory',
               'joint trajectory goal, feedback desired/actual/error, result code'),
    ActionSpec('move_to_goal', 'move_to_goal', 'flexarm_interfaces/action/MoveToGoal',
               'goal: target joint positions [rad]; feedback: distance [rad], '
               'controllability (0..1), solve time [s]; result: reached, error code, message'),
)

ACTIONS: dict[str, ActionSpec] = {spec.key: spec for spec in _ACTION_SPECS}


def action(key: str) -> ActionSpec:
    """Look an action up by key; raises UnknownTopicError naming the accepted keys."""
    try:
        return ACTIONS[key]
    except KeyError:
        raise UnknownTopicError(
            f'unknown action key {key!r}; known: {", ".join(sorted(ACTIONS))}') from None


def topic(key: str) -> TopicSpec:
    """Look a topic up by key; raises UnknownTopicError naming the accepted keys."""
    try:
        return TOPICS[key]
    except KeyError:
        raise UnknownTopicError(
            f'unknown topic key {key!r}; known: {", ".join(sorted(TOPICS))}') from None
