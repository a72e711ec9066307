"""A robot's undeformed kinematic chain as data (for geometric metrics and symbolic FK).

Serial chain from the base: each joint has a fixed origin transform relative to the previous
joint's frame (xyz [m], rpy [rad], URDF convention) and a unit axis in its own frame. Actuated
joints are the robot's joints; elastic joints stand for a vibration plane: their axis is the
plane's normal n_i (the bending rotation axis), so the geometric controllability of joint j on
plane i is f_ji = |z_j · n_i| ([EAMPC], eq. 17) evaluated with forward kinematics.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class ChainJoint:
    """One joint of the chain. kind: 'actuated' or 'elastic' (one entry per vibration plane,
    placed at the elastic link's root)."""

    name: str
    kind: str
    xyz: tuple[float, float, float]
    rpy: tuple[float, float, float]
    axis: tuple[float, float, float]


@dataclass(frozen=True)
class Chain:
    joints: tuple[ChainJoint, ...]
    tip_xyz: tuple[float, float, float] = (0.0, 0.0, 0.0)

    @property
    def actuated(self) -> tuple[str, ...]:
        return tuple(j.name for j in self.joints if j.kind == 'actuated')

    @property
    def planes(self) -> tuple[str, ...]:
        return tuple(j.name for j in self.joints if j.kind == 'elastic')


def rpy_matrix(rpy) -> np.ndarray:
    """Rotation matrix R = Rz(yaw) Ry(pitch) Rx(roll) (URDF)."""
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def axis_angle(axis, angle: float) -> np.ndarray:
    """Rotation by `angle` about unit `axis` (Rodrigues)."""
    k = np.asarray(axis, dtype=float)
    k = k / np.linalg.norm(k)
    Kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(angle) * Kx + (1 - np.cos(angle)) * Kx @ Kx


def world_axes(chain: Chain, q) -> dict[str, np.ndarray]:
    """World-frame unit axis of every joint at actuated configuration q (elastic joints at 0)."""
    q = np.asarray(q, dtype=float)
    R = np.eye(3)
    out = {}
    k = 0
    for j in chain.joints:
        R = R @ rpy_matrix(j.rpy)
        out[j.name] = R @ np.asarray(j.axis, dtype=float)
        if j.kind == 'actuated':
            R = R @ axis_angle(j.axis, q[k])
            k += 1
    return out


def geometric_controllability(chain: Chain, q) -> np.ndarray:
    """F[j, i] = |z_j · n_i| for actuated joints j upstream of plane i (0 downstream)."""
    axes = world_axes(chain, q)
    names = [j.name for j in chain.joints]
    act, planes = chain.actuated, chain.planes
    F = np.zeros((len(act), len(planes)))
    for i, p in enumerate(planes):
        for jj, a in enumerate(act):
            if names.index(a) < names.index(p):
                F[jj, i] = abs(float(axes[a] @ axes[p]))
    return F
