"""Disturbance wrenches expressed in a link's frame, turned into the world frame the plants take.

ROS convention: a WrenchStamped is expressed in its ``header.frame_id``. flexarm reads
``frame_id`` = a link name as: force [N] and torque [N·m] in that link's frame, acting at the
link's tip; ``world`` or empty = world-frame components, acting at the tip of the last link
(`flexarm_msgs_py.convert.read_wrench`). Plants take world-frame wrenches, so the sim loop
rotates each link-frame wrench with the link's current orientation, R_link(q), before every
constant-input segment: f_world = R_link f_link, m_world = R_link m_link.

R_link is the link's undeformed body frame from the plant's kinematic chain
(`Plant.kinematics`, URDF convention) at the measured joint positions q; the elastic
deflection's rotation (small) is neglected. A link is found in the chain as the elastic joint
of its vibration plane (named as the link, or ``<link>_plane``); a rigid link pairs with the
actuated joint of the same index in ``plant.link_names``, else with the last actuated joint.
"""
from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from flexarm_msgs_py.values import Wrench
from flexarm_nodes.models.kinematics import Chain, axis_angle, rpy_matrix


def link_rotations(chain: Chain, link_names: Sequence[str], q) -> dict[str, np.ndarray]:
    """R_link (3×3, link frame → world) of every link at joint positions q (module doc)."""
    q = np.asarray(q, dtype=float)
    R = np.eye(3)
    after_joint: list[np.ndarray] = []
    at_plane: dict[str, np.ndarray] = {}
    k = 0
    for j in chain.joints:
        R = R @ rpy_matrix(j.rpy)
        if j.kind == 'actuated':
            R = R @ axis_angle(j.axis, q[k])
            after_joint.append(R)
            k += 1
        else:
            at_plane[j.name] = R
    out = {}
    for i, link in enumerate(link_names):
        rot = at_plane.get(link, at_plane.get(f'{link}_plane'))
        if rot is None:
            rot = after_joint[min(i, len(after_joint) - 1)] if after_joint else np.eye(3)
        out[link] = rot
    return out


def to_world(wrenches: Sequence[Wrench], chain: Chain | None, link_names: Sequence[str],
             q) -> tuple[Wrench, ...]:
    """The wrenches with world-frame components (world-frame ones unchanged). Without a
    chain every frame is taken as the world frame."""
    if chain is None or not any(w.frame for w in wrenches):
        return tuple(wrenches)
    rots = link_rotations(chain, link_names, q)
    out = []
    for w in wrenches:
        R = rots.get(w.frame) if w.frame else None
        if R is None:
            out.append(w)
            continue
        out.append(Wrench(w.link, R @ np.asarray(w.force, float),
                          R @ np.asarray(w.torque, float), w.stamp_ns))
    return tuple(out)
