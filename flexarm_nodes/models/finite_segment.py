"""Pinocchio model of a finite-segment arm (rigid finite elements for the elastic links).

Each elastic link of length L is cut into n sections of length Δ = L/n; a passive revolute
joint (spring k = EI/Δ, damper d = β k) sits in the middle of every section, at
x_k = (k − ½)Δ, so the rigid pieces are [0, Δ/2] (part of the link root body), n − 1 pieces of
length Δ and a last piece of length Δ/2 carrying the tip (Wittbrodt, Adamiec-Wójcik & Wojciech,
"Dynamics of Flexible Multibody Systems: Rigid Finite Element Method", ch. 2). With this
layout the static tip deflection under a tip load P is PL³/3EI · (1 − 1/(4n²)) and the strain
at a passive joint is ε = κ c = (k η / EI) c = η c / Δ.

The geometric coupling between the joints and the vibration planes ([EAMPC], §2) is not
imposed anywhere: it follows from the joint and passive-joint axes in the kinematic tree.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from flexarm_nodes.models.finite_segment_spec import ArmSpec, ElasticSpec, Inertial
from flexarm_nodes.models.kinematics import Chain, ChainJoint


def revolute(axis: np.ndarray) -> pin.JointModel:
    """The cheapest pinocchio revolute joint model for a unit axis."""
    a = np.asarray(axis, dtype=float)
    for i, jm in enumerate((pin.JointModelRX, pin.JointModelRY, pin.JointModelRZ)):
        e = np.zeros(3)
        e[i] = 1.0
        if np.allclose(a, e, atol=1e-12):
            return jm()
    return pin.JointModelRevoluteUnaligned(a)


def se3(xyz, rpy=(0.0, 0.0, 0.0)) -> pin.SE3:
    return pin.SE3(pin.rpy.rpyToMatrix(np.asarray(rpy, dtype=float)),
                   np.asarray(xyz, dtype=float))


def pin_inertia(body: Inertial) -> pin.Inertia:
    return pin.Inertia(body.mass, np.asarray(body.com, dtype=float),
                       np.asarray(body.inertia, dtype=float))


def beam_piece(e: ElasticSpec, start: float, length: float) -> pin.Inertia:
    """Inertia of the beam piece [start, start + length] in a frame at x = start: a slender
    rod (m l²/12 about the transverse axes) plus the section's rotary inertia ρ l I."""
    m = e.density * e.area * length
    x = np.array([1.0, 0.0, 0.0])
    b = np.asarray(e.bending_axis, dtype=float)
    d = np.cross(x, b)
    i_b, i_d = e.second_moment, max(e.polar_moment - e.second_moment, 0.0)
    inertia = (m * length ** 2 / 12.0 * (np.eye(3) - np.outer(x, x))
               + e.density * length * (i_b * np.outer(b, b) + i_d * np.outer(d, d)
                                       + e.polar_moment * np.outer(x, x)))
    return pin.Inertia(m, np.array([length / 2.0, 0.0, 0.0]), inertia)


@dataclass
class ElasticLink:
    """Where one elastic link lives in the pinocchio model."""

    name: str
    spec: ElasticSpec
    dofs: np.ndarray          # v indices of its passive joints, root to tip
    joint_ids: list[int]      # pinocchio joint ids of its passive joints
    root_joint: int           # the actuated joint carrying the root piece


@dataclass
class ArmModel:
    """The pinocchio model and the index maps the plant needs."""

    model: pin.Model
    actuated: np.ndarray                 # v indices of the actuated joints (spec order)
    passive: np.ndarray                  # v indices of the passive joints (z order)
    passive_names: tuple[str, ...]
    stiffness: np.ndarray                # (nv,) spring stiffness per dof (0: actuated)
    elastic_links: list[ElasticLink]
    link_tip: dict[str, int] = field(default_factory=dict)     # link -> tip frame id
    link_points: dict[str, list[tuple[int, pin.SE3]]] = field(default_factory=dict)
    joint_axes: list[np.ndarray] = field(default_factory=list)  # per pinocchio joint (1..)
    body_names: list[str] = field(default_factory=list)         # per pinocchio joint (1..)


def _place_on_link(arm: ArmModel, link_name: str, position: float | None,
                   xyz: np.ndarray) -> tuple[int, pin.SE3]:
    """(joint id, placement) of a point at `position` along an elastic link (+ xyz offset in
    the segment frame), or at xyz in a rigid link's frame."""
    for el in arm.elastic_links:
        if el.name == link_name:
            s = el.spec.length if position is None else position
            xs = el.spec.spring_positions()
            k = int(np.searchsorted(xs, s, side='right')) - 1
            if k < 0:
                return el.root_joint, se3(np.array([s, 0.0, 0.0]) + xyz)
            return el.joint_ids[k], se3(np.array([s - xs[k], 0.0, 0.0]) + xyz)
    fid = arm.link_tip[link_name]
    return arm.model.frames[fid].parentJoint, se3(xyz)


def build_model(spec: ArmSpec) -> ArmModel:
    """The pinocchio model of `spec` (passive joints named <link>_e<k>, k = 1..n)."""
    model = pin.Model()
    model.name = spec.name
    model.gravity = pin.Motion(np.asarray(spec.gravity, dtype=float), np.zeros(3))
    parent, parent_frame = 0, se3(spec.base_xyz, spec.base_rpy)
    act_ids, passive_ids, passive_names = [], [], []
    k_of: dict[int, float] = {}
    armature: dict[int, float] = {}
    arm = ArmModel(model, np.zeros(0, int), np.zeros(0, int), (), np.zeros(0), [])
    for js in spec.joints:
        lk = js.link
        jid = model.addJoint(parent, revolute(js.axis), parent_frame * se3(js.xyz, js.rpy),
                             js.name)
        arm.joint_axes.append(np.asarray(js.axis, dtype=float))
        arm.body_names.append(lk.name)
        act_ids.append(jid)
        armature[jid] = js.actuator.armature
        model.appendBodyToJoint(jid, pin_inertia(lk.body), pin.SE3.Identity())
        points = [(jid, pin.SE3.Identity())]
        if lk.elastic is None:
            tip_joint, tip_place = jid, pin.SE3.Identity()
        else:
            e = lk.elastic
            dx = e.spacing
            model.appendBodyToJoint(jid, beam_piece(e, 0.0, dx / 2), pin.SE3.Identity())
            prev, prev_x, ids = jid, 0.0, []
            for k, xk in enumerate(e.spring_positions()):
                name = f'{lk.name}_e{k + 1}'
                pid = model.addJoint(prev, revolute(e.bending_axis),
                                     se3([xk - prev_x, 0.0, 0.0]), name)
                arm.joint_axes.append(np.asarray(e.bending_axis, dtype=float))
                arm.body_names.append(f'{lk.name}_seg{k + 1}')
                seg = dx if k < e.segments - 1 else dx / 2
                model.appendBodyToJoint(pid, beam_piece(e, 0.0, seg), pin.SE3.Identity())
                points.append((pid, pin.SE3.Identity()))
                ids.append(pid)
                passive_ids.append(pid)
                passive_names.append(name)
                k_of[pid] = e.spring_stiffness
                prev, prev_x = pid, xk
            arm.elastic_links.append(ElasticLink(lk.name, e, np.zeros(0, int), ids, jid))
            tip_joint, tip_place = prev, se3([e.length - prev_x, 0.0, 0.0])
        model.appendBodyToJoint(tip_joint, pin_inertia(lk.tip), tip_place)
        arm.link_tip[lk.name] = model.addFrame(
            pin.Frame(f'{lk.name}_tip', tip_joint, 0, tip_place, pin.FrameType.OP_FRAME))
        end = tip_place * se3(lk.end_xyz, lk.end_rpy)
        if lk.elastic is not None or np.linalg.norm(lk.end_xyz) > 0:
            points.append((tip_joint, end if lk.elastic is None else tip_place))
        arm.link_points[lk.name] = points
        parent, parent_frame = tip_joint, end
    idx_v = {j: model.joints[j].idx_v for j in range(1, model.njoints)}
    arm.actuated = np.array([idx_v[j] for j in act_ids], dtype=int)
    arm.passive = np.array([idx_v[j] for j in passive_ids], dtype=int)
    arm.passive_names = tuple(passive_names)
    arm.stiffness = np.zeros(model.nv)
    for j, kk in k_of.items():
        arm.stiffness[idx_v[j]] = kk
    for j, a in armature.items():
        model.armature[idx_v[j]] = a
    for el in arm.elastic_links:
        el.dofs = np.array([idx_v[j] for j in el.joint_ids], dtype=int)
    if spec.accel is not None:
        a = spec.accel
        jid, place = _place_on_link(arm, a.link, a.position, a.xyz)
        model.addFrame(pin.Frame(a.frame, jid, 0, place, pin.FrameType.SENSOR))
    return arm


def gauge_row(arm: ArmModel, link: str, position: float | None) -> np.ndarray:
    """Row r (nv,) with strain [µε] = r · q for a gauge at `position` on `link`:
    ε(s) = c κ(s), κ at the passive joints η_k/Δ, linearly interpolated (or extrapolated
    from the nearest two) to s; default s = x_1."""
    el = next(e for e in arm.elastic_links if e.name == link)
    e = el.spec
    row = np.zeros(arm.model.nv)
    scale = 1e6 * e.half_thickness / e.spacing
    xs = e.spring_positions()
    if position is None or e.segments == 1:
        row[el.dofs[0]] = scale
        return row
    k = int(np.clip(np.searchsorted(xs, position) - 1, 0, e.segments - 2))
    w = (position - xs[k]) / (xs[k + 1] - xs[k])
    row[el.dofs[k]] = scale * (1.0 - w)
    row[el.dofs[k + 1]] = scale * w
    return row


def kinematic_chain(spec: ArmSpec) -> Chain:
    """The undeformed chain: actuated joints plus one 'elastic' joint per elastic link (at its
    root, axis = the bending axis = the vibration plane's normal)."""
    joints = []
    carry = se3(spec.base_xyz, spec.base_rpy)
    for js in spec.joints:
        origin = carry * se3(js.xyz, js.rpy)
        joints.append(ChainJoint(js.name, 'actuated', _floats(origin.translation),
                                 _floats(pin.rpy.matrixToRpy(origin.rotation)),
                                 _floats(js.axis)))
        lk = js.link
        if lk.elastic is not None:
            joints.append(ChainJoint(lk.name, 'elastic', (0.0, 0.0, 0.0), (0.0, 0.0, 0.0),
                                     _floats(lk.elastic.bending_axis)))
            tip = se3([lk.elastic.length, 0.0, 0.0])
        else:
            tip = pin.SE3.Identity()
        carry = tip * se3(lk.end_xyz, lk.end_rpy)
    return Chain(tuple(joints), _floats(carry.translation))


def _floats(v) -> tuple[float, float, float]:
    a, b, c = (float(x) for x in v)
    return (a, b, c)
