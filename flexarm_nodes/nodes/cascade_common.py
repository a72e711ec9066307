"""Shared set-up of the inner-cascade nodes: the robot's names, inertias and limits. No
algorithm here (the cores are in control/, estimation/).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from flexarm_nodes.errors import ConfigError
from flexarm_nodes.models.linear import LinearModel
from flexarm_nodes.models.plant import Capability, Plant
from flexarm_nodes.models.registry import build_plant
from flexarm_nodes.models.robot_facts import (
    joint_inertia,
    position_limits,
    torque_limits,
    velocity_limits,
)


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
    gravity = plant.gravity_torque if Capability.GRAVITY_TORQUE in plant.capabilities \
        else None
    return RobotInfo(plant, lm, tuple(plant.joint_names), tuple(plant.gauge_names),
                     tuple(plant.pzt_names), joint_inertia(plant), torque_limits(plant),
                     position_limits(plant), velocity_limits(plant), gravity)
