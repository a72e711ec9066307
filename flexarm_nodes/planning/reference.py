"""[EAMPC] reference data: Table 2 experiments and TUDORA's kinematic chain.

The chain here is the planner's stand-in for robots without a plant model on this machine:
joint 1 about z (yaw), joint 2 about y (shoulder), vibration plane 1 at the root of link 1 with
normal z in the link frame (f_11 = |cos q2|), joint 3 about y at the elbow, plane 2 normal y
(f_32 = 1). Prefer ``build_plant('tudora3').kinematics()`` where available
(:func:`planner_chain`).
"""
from __future__ import annotations

import math

import numpy as np

from flexarm_nodes.models.kinematics import Chain, ChainJoint

PI = math.pi

#: Table 2: (start q(0), target q_ref) [rad]
EXPERIMENTS: dict[int, tuple[tuple[float, ...], tuple[float, ...]]] = {
    1: ((-PI / 2, 0.0, PI / 2), (PI / 2, 0.0, PI / 2)),
    2: ((-PI / 2, -PI / 4, PI / 2), (PI / 2, -PI / 4, PI / 2)),
    3: ((-PI / 2, -PI / 2, PI / 2), (PI / 2, -PI / 2, PI / 2)),
    4: ((-PI / 2, 0.0, 0.0), (PI / 2, -PI / 2, PI / 2)),
}


def experiment(number: int) -> tuple[np.ndarray, np.ndarray]:
    """(start, goal) of Table 2 experiment `number` (1..4)."""
    if number not in EXPERIMENTS:
        raise ValueError(f'experiment {number!r}: expected one of 1, 2, 3, 4 ([EAMPC] Table 2)')
    start, goal = EXPERIMENTS[number]
    return np.array(start), np.array(goal)


def tudora3_reference_chain() -> Chain:
    """TUDORA's undeformed chain (0.5 m links) as described in the module docstring."""
    return Chain((
        ChainJoint('joint1', 'actuated', (0.0, 0.0, 0.2), (0.0, 0.0, 0.0), (0.0, 0.0, 1.0)),
        ChainJoint('joint2', 'actuated', (0.0, 0.0, 0.05), (0.0, 0.0, 0.0), (0.0, 1.0, 0.0)),
        ChainJoint('plane1', 'elastic', (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 1.0)),
        ChainJoint('joint3', 'actuated', (0.5, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 1.0, 0.0)),
        ChainJoint('plane2', 'elastic', (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 1.0, 0.0)),
    ), tip_xyz=(0.5, 0.0, 0.0))


def planner_chain(robot: str = 'tudora3') -> Chain:
    """The robot's chain from its plant model; for tudora3 the reference chain if the plant
    model cannot be built here (e.g. its robot file is not installed)."""
    try:
        from flexarm_nodes.models.registry import build_plant

        chain = build_plant(robot).kinematics()
        if chain is not None:
            return chain
    except Exception:  # plant model not available: fall back below
        if robot != 'tudora3':
            raise
    if robot == 'tudora3':
        return tudora3_reference_chain()
    raise ValueError(f'robot {robot!r} has no kinematic chain')
