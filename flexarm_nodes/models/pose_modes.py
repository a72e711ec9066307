"""Natural frequencies of a robot at one named pose, with single-joint closed forms
(the value of the POSE_FREQUENCIES capability, models/plant.py; ROS-free)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class PoseModes:
    """Frequencies [Hz] at pose `name` (joint positions `q` [rad]): the coupled modes with
    the motors locked (`locked`, ascending) and free (`free`, the elastic ones ascending),
    and per joint (joint order) the single-joint closed forms - that joint elastic, every
    other joint rigid, no gravity stiffness: f_locked,j = √(K_j / M_jj) / 2π and
    f_free,j = √(K_j (1/B_j + 1/M_jj)) / 2π (`single_locked`, `single_free`). `test` marks
    the pose the robot file's stiffnesses were chosen for."""

    name: str
    q: np.ndarray
    locked: np.ndarray
    free: np.ndarray
    single_locked: np.ndarray
    single_free: np.ndarray
    test: bool = False
