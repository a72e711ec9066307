"""The frame tree of a finite-segment arm (its URDF's links) by pinocchio forward kinematics.

Every pinocchio joint i (actuated or passive) is a URDF revolute joint from body
parent(i) to body i (models/finite_segment_urdf.py); its child link's pose in the parent
link is ``liMi[i] = jointPlacement[i] · exp(q_i axis_i)``, exactly what a
robot_state_publisher computes from the joint angle. The tip and sensor frames (pinocchio
OP_FRAME / SENSOR frames) are fixed to their body.
"""
from __future__ import annotations

import numpy as np
import pinocchio as pin

from flexarm_msgs_py.values import FrameTransform
from flexarm_nodes.models.finite_segment import ArmModel
from flexarm_nodes.models.kinematics import frame_transform


def _body_names(arm: ArmModel) -> list[str]:
    return ['base_link'] + list(arm.body_names)


def moving_frames(arm: ArmModel, data: pin.Data, q: np.ndarray) -> list[FrameTransform]:
    """Child-in-parent pose of every body at configuration q (pinocchio order); `data` is
    scratch (its kinematics are overwritten)."""
    model, body = arm.model, _body_names(arm)
    pin.forwardKinematics(model, data, q)
    out = []
    for i in range(1, model.njoints):
        x, y, z, qx, qy, qz, qw = pin.SE3ToXYZQUAT(data.liMi[i]).tolist()
        out.append(FrameTransform(body[model.parents[i]], body[i], (x, y, z),
                                  (qx, qy, qz, qw)))
    return out


def fixed_frames(arm: ArmModel) -> list[FrameTransform]:
    """The tip and sensor frames in their bodies."""
    body = _body_names(arm)
    return [frame_transform(body[fr.parentJoint], fr.name, fr.placement.rotation,
                            fr.placement.translation)
            for fr in arm.model.frames
            if fr.type in (pin.FrameType.OP_FRAME, pin.FrameType.SENSOR)]


def joint_order(arm: ArmModel) -> tuple[tuple[str, ...], np.ndarray, np.ndarray]:
    """(URDF joint names, their q indices, their v indices) in pinocchio joint order."""
    model = arm.model
    ids = range(1, model.njoints)
    return (tuple(model.names[i] for i in ids),
            np.array([model.joints[i].idx_q for i in ids], dtype=int),
            np.array([model.joints[i].idx_v for i in ids], dtype=int))
