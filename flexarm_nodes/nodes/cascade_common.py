"""Shared set-up of the inner-cascade nodes: the robot's names, inertias and limits, status
messages and throttled warnings. No algorithm here (the cores are in control/, estimation/).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from flexarm_msgs_py.convert import make_status
from flexarm_msgs_py.qos import topic_qos
from flexarm_msgs_py.topics import topic
from flexarm_msgs_py.values import Level, StatusEntry
from flexarm_nodes.errors import ConfigError
from flexarm_nodes.models.linear import LinearModel
from flexarm_nodes.models.plant import Plant
from flexarm_nodes.models.registry import build_plant
from flexarm_nodes.sim.loop import joint_inertia, torque_limits

WARN_THROTTLE_S = 1.0


@dataclass(frozen=True)
class RobotInfo:
    """What the cascade nodes need to know about the robot (from its model)."""

    plant: Plant
    lm: LinearModel
    joint_names: tuple[str, ...]
    gauge_names: tuple[str, ...]
    pzt_names: tuple[str, ...]
    inertia: np.ndarray
    torque_limits: np.ndarray
    position_limits: np.ndarray      # (n, 2), ±inf if the robot gives none
    velocity_limits: np.ndarray      # inf if none
    gravity: object = None           # q -> holding torque [N·m] (None: no gravity)


def load_robot(name: str, q0=None) -> RobotInfo:
    """Build the robot's model (ConfigError with the file/field for bad robots)."""
    plant = build_plant(name)
    n = plant.n_joints
    q = np.zeros(n) if q0 is None or len(q0) == 0 else np.asarray(q0, dtype=float)
    if q.size != n:
        raise ConfigError(f'initial_q: expected {n} values for {plant.name}, got {q.size}')
    plant.reset(q)
    lm = plant.linearize(q)
    pos = getattr(plant, 'position_limits', None)
    pos = np.tile([-np.inf, np.inf], (n, 1)) if pos is None else np.asarray(pos, float)
    vel = getattr(plant, 'velocity_limits', None)
    vel = np.full(n, np.inf) if vel is None else np.asarray(vel, float)
    gravity = getattr(plant, 'gravity_torque', None)
    return RobotInfo(plant, lm, tuple(plant.joint_names), tuple(plant.gauge_names),
                     tuple(plant.pzt_names), joint_inertia(plant), torque_limits(plant),
                     pos, vel, gravity if callable(gravity) else None)


class StatusPublisher:
    """Publishes DiagnosticArray on `status` (one entry named after the node)."""

    def __init__(self, node, name: str) -> None:
        self.node, self.name = node, name
        self.pub = node.create_publisher(topic('status').msg_class(), topic('status').name,
                                         topic_qos('status'))

    def publish(self, stamp_ns: int, level: Level, message: str, values: dict) -> None:
        entry = StatusEntry(self.name, level, message, '',
                            {str(k): str(v) for k, v in values.items()})
        self.pub.publish(make_status(stamp_ns, [entry]))


def warn_throttled(node, text: str) -> None:
    node.get_logger().warning(text, throttle_duration_sec=WARN_THROTTLE_S)
