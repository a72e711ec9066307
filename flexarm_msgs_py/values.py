"""Plain value types carried on the wire, independent of rclpy."""
from __future__ import annotations

from dataclasses import dataclass, field
from enum import IntEnum

import numpy as np


class Level(IntEnum):
    """diagnostic_msgs/DiagnosticStatus levels."""

    OK = 0
    WARN = 1
    ERROR = 2
    STALE = 3


@dataclass(frozen=True)
class StatusEntry:
    """One diagnostic status: a node's health or an event, with key/value details."""

    name: str
    level: Level = Level.OK
    message: str = ''
    hardware_id: str = ''
    values: dict[str, str] = field(default_factory=dict)


@dataclass(frozen=True)
class Trajectory:
    """A timed joint trajectory.

    times: (N,) seconds from start, strictly increasing.
    positions: (N, n) [rad]; velocities/accelerations: (N, n) or None.
    """

    joint_names: tuple[str, ...]
    times: np.ndarray
    positions: np.ndarray
    velocities: np.ndarray | None = None
    accelerations: np.ndarray | None = None


@dataclass(frozen=True)
class Wrench:
    """An external force [N] and torque [N·m] acting at the tip of `link`.

    frame: the frame the components are expressed in: '' = world, else a link name (a
    WrenchStamped's header.frame_id; the sim rotates it to world, sim/wrench_frames.py).
    """

    link: str
    force: np.ndarray
    torque: np.ndarray
    stamp_ns: int = 0
    frame: str = ''


@dataclass(frozen=True)
class FrameTransform:
    """The pose of frame `child` in frame `parent` (a geometry_msgs/TransformStamped without
    its stamp): p_parent = R(rotation) p_child + translation.

    translation: (x, y, z) [m]; rotation: unit quaternion (x, y, z, w), as ROS orders it.
    """

    parent: str
    child: str
    translation: tuple[float, float, float]
    rotation: tuple[float, float, float, float]


@dataclass(frozen=True)
class JointTolerance:
    """control_msgs/JointTolerance as sent: position [rad], velocity [rad/s], acceleration
    [rad/s²]; 0 = the controller's default, -1 = no tolerance."""

    name: str
    position: float = 0.0
    velocity: float = 0.0
    acceleration: float = 0.0


@dataclass(frozen=True)
class TrajectoryGoal:
    """A FollowJointTrajectory goal as received, before any validation (ragged points kept
    as sent, so the validator can say which point is wrong).

    times: time_from_start of each point [s]; positions/velocities/accelerations/efforts: one
    tuple per point in `joint_names` order, empty where the point has none; stamp_ns: the
    trajectory header's stamp (0 = start now); multi_dof_joints: how many multi-DOF joints
    the goal names; goal_time_tolerance [s].
    """

    joint_names: tuple[str, ...]
    times: tuple[float, ...]
    positions: tuple[tuple[float, ...], ...]
    velocities: tuple[tuple[float, ...], ...]
    accelerations: tuple[tuple[float, ...], ...]
    efforts: tuple[tuple[float, ...], ...]
    stamp_ns: int = 0
    multi_dof_joints: int = 0
    path_tolerance: tuple[JointTolerance, ...] = ()
    goal_tolerance: tuple[JointTolerance, ...] = ()
    goal_time_tolerance: float = 0.0
