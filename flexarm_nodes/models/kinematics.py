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

from flexarm_msgs_py.values import FrameTransform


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


def quaternion_xyzw(R) -> tuple[float, float, float, float]:
    """Unit quaternion (x, y, z, w) of rotation matrix R (Shepperd's method: the largest of
    w², x², y², z² is taken from the trace, the others from the off-diagonal sums), w ≥ 0."""
    R = np.asarray(R, dtype=float)
    tr = R[0, 0] + R[1, 1] + R[2, 2]
    if tr > 0.0:
        s = 2.0 * np.sqrt(1.0 + tr)
        q = ((R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s,
             0.25 * s)
    elif R[0, 0] > R[1, 1] and R[0, 0] > R[2, 2]:
        s = 2.0 * np.sqrt(1.0 + R[0, 0] - R[1, 1] - R[2, 2])
        q = (0.25 * s, (R[0, 1] + R[1, 0]) / s, (R[0, 2] + R[2, 0]) / s,
             (R[2, 1] - R[1, 2]) / s)
    elif R[1, 1] > R[2, 2]:
        s = 2.0 * np.sqrt(1.0 + R[1, 1] - R[0, 0] - R[2, 2])
        q = ((R[0, 1] + R[1, 0]) / s, 0.25 * s, (R[1, 2] + R[2, 1]) / s,
             (R[0, 2] - R[2, 0]) / s)
    else:
        s = 2.0 * np.sqrt(1.0 + R[2, 2] - R[0, 0] - R[1, 1])
        q = ((R[0, 2] + R[2, 0]) / s, (R[1, 2] + R[2, 1]) / s, 0.25 * s,
             (R[1, 0] - R[0, 1]) / s)
    v = np.array(q, dtype=float)
    v /= np.linalg.norm(v)
    if v[3] < 0.0:
        v = -v
    return (float(v[0]), float(v[1]), float(v[2]), float(v[3]))


def quaternion_matrix(quat) -> np.ndarray:
    """Rotation matrix of a quaternion (x, y, z, w) (normalised first)."""
    x, y, z, w = np.asarray(quat, dtype=float) / np.linalg.norm(quat)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def chain_link_name(joint: str) -> str:
    """The URDF child link of a chain joint (sim/urdf.py's minimal URDF): '<joint>_link'."""
    return f'{joint}_link'


def chain_frames(chain: Chain | None, q, joint_names: tuple[str, ...] = ()
                 ) -> tuple[list[tuple[str, str, np.ndarray, np.ndarray]],
                            list[tuple[str, str, np.ndarray, np.ndarray]]]:
    """(moving, fixed) frames of the undeformed chain at actuated configuration q, named as
    the minimal URDF names them: each entry (parent, child, R, p) with p_parent = R p_child + p.
    Actuated joints move (origin · rotation about the axis by q_k); elastic joints are fixed
    (undeformed); 'tip' is fixed on the last link. Without a chain: revolute z joints named
    `joint_names` at the origin."""
    q = np.asarray(q, dtype=float)
    if chain is None:
        chain = Chain(tuple(ChainJoint(j, 'actuated', (0.0, 0.0, 0.0), (0.0, 0.0, 0.0),
                                       (0.0, 0.0, 1.0)) for j in joint_names))
    moving, fixed = [], []
    parent, k = 'base_link', 0
    for j in chain.joints:
        child = chain_link_name(j.name)
        R = rpy_matrix(j.rpy)
        if j.kind == 'actuated':
            moving.append((parent, child, R @ axis_angle(j.axis, q[k]),
                           np.asarray(j.xyz, dtype=float)))
            k += 1
        else:
            fixed.append((parent, child, R, np.asarray(j.xyz, dtype=float)))
        parent = child
    fixed.append((parent, 'tip', np.eye(3), np.asarray(chain.tip_xyz, dtype=float)))
    return moving, fixed


def frame_transform(parent: str, child: str, R, p) -> FrameTransform:
    """FrameTransform of child in parent from a rotation matrix R and translation p [m]."""
    p = np.asarray(p, dtype=float)
    return FrameTransform(parent, child, (float(p[0]), float(p[1]), float(p[2])),
                          quaternion_xyzw(R))
