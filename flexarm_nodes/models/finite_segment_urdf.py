"""URDF text of a finite-segment arm (for robot_description), written from its pinocchio model.

One URDF link per pinocchio body (the actuated links and every rigid segment of the elastic
links), revolute joints for the actuated joints (limits from the robot file) and for the
passive joints (named as the plant's ``elastic_names``, so a viewer can be fed their angles),
fixed joints for the tip and sensor frames, and a visual and an identical collision element
per shape of models/finite_segment_visuals.py (beam pieces as boxes, rigid links as
cylinders, lumped masses as spheres). Loading it back with pinocchio reproduces the mass
matrix except for the armature (URDF has no rotor inertia field).
"""
from __future__ import annotations

from xml.sax.saxutils import quoteattr

import numpy as np
import pinocchio as pin

from flexarm_nodes.models.finite_segment import ArmModel
from flexarm_nodes.models.finite_segment_visuals import Shape

MATERIALS = (('beam', '0.75 0.78 0.82 1'), ('body', '0.25 0.35 0.55 1'))


def _origin(M: pin.SE3) -> str:
    xyz = ' '.join(f'{v:.9g}' for v in M.translation)
    rpy = ' '.join(f'{v:.9g}' for v in pin.rpy.matrixToRpy(M.rotation))
    return f'<origin xyz="{xyz}" rpy="{rpy}"/>'


def _inertial(inertia: pin.Inertia) -> str:
    mass = max(float(inertia.mass), 1e-9)
    com = ' '.join(f'{v:.9g}' for v in inertia.lever)
    Ic = inertia.inertia
    return (f'<inertial><origin xyz="{com}" rpy="0 0 0"/><mass value="{mass:.9g}"/>'
            f'<inertia ixx="{Ic[0, 0]:.9g}" ixy="{Ic[0, 1]:.9g}" ixz="{Ic[0, 2]:.9g}" '
            f'iyy="{Ic[1, 1]:.9g}" iyz="{Ic[1, 2]:.9g}" izz="{Ic[2, 2]:.9g}"/></inertial>')


def _geometry(shape: Shape) -> str:
    if shape.kind == 'box':
        return f'<box size="{" ".join(f"{v:.9g}" for v in shape.size)}"/>'
    if shape.kind == 'cylinder':
        return f'<cylinder radius="{shape.size[0]:.9g}" length="{shape.size[1]:.9g}"/>'
    return f'<sphere radius="{shape.size[0]:.9g}"/>'


def _shapes(shapes: list[Shape]) -> str:
    out = []
    for sh in shapes:
        origin = (f'<origin xyz="{" ".join(f"{v:.9g}" for v in sh.xyz)}" '
                  f'rpy="{" ".join(f"{v:.9g}" for v in sh.rpy)}"/>')
        mat = 'beam' if sh.kind == 'box' else 'body'
        out.append(f'<visual>{origin}<geometry>{_geometry(sh)}</geometry>'
                   f'<material name="{mat}"/></visual>')
        out.append(f'<collision>{origin}<geometry>{_geometry(sh)}</geometry></collision>')
    return ''.join(out)


def arm_urdf(arm: ArmModel, limits: dict[str, tuple[float, float, float, float]] | None = None,
             shapes: dict[str, list[Shape]] | None = None) -> str:
    """URDF text. limits: joint name → (lower, upper, velocity, effort) for actuated joints;
    shapes: body name → visual/collision shapes (none when omitted)."""
    model = arm.model
    limits, shapes = limits or {}, shapes or {}
    body = ['base_link'] + list(arm.body_names)
    lines = ['<?xml version="1.0"?>', f'<robot name={quoteattr(model.name)}>']
    lines += [f'  <material name="{n}"><color rgba="{c}"/></material>' for n, c in MATERIALS]
    lines.append('  <link name="base_link"/>')
    passive = set(arm.passive_names)
    for i in range(1, model.njoints):
        lines.append(f'  <link name={quoteattr(body[i])}>{_inertial(model.inertias[i])}'
                     f'{_shapes(shapes.get(body[i], []))}</link>')
        name = model.names[i]
        axis = ' '.join(f'{v:.9g}' for v in np.asarray(arm.joint_axes[i - 1]))
        if name in passive:
            k = float(arm.stiffness[model.joints[i].idx_v])
            lim = '<limit lower="-3.14159" upper="3.14159" velocity="100" effort="0"/>'
            extra = f'<!-- passive spring joint, stiffness {k:.6g} N·m/rad -->'
        else:
            lo, hi, vel, eff = limits.get(name, (-3.14159, 3.14159, 10.0, 100.0))
            lim = f'<limit lower="{lo:.9g}" upper="{hi:.9g}" velocity="{vel:.9g}" ' \
                  f'effort="{eff:.9g}"/>'
            extra = ''
        lines.append(f'  <joint name={quoteattr(name)} type="revolute">'
                     f'<parent link={quoteattr(body[model.parents[i]])}/>'
                     f'<child link={quoteattr(body[i])}/>{_origin(model.jointPlacements[i])}'
                     f'<axis xyz="{axis}"/>{lim}{extra}</joint>')
    for fr in model.frames:
        if fr.type not in (pin.FrameType.OP_FRAME, pin.FrameType.SENSOR):
            continue
        lines.append(f'  <link name={quoteattr(fr.name)}/>')
        lines.append(f'  <joint name={quoteattr(fr.name + "_joint")} type="fixed">'
                     f'<parent link={quoteattr(body[fr.parentJoint])}/>'
                     f'<child link={quoteattr(fr.name)}/>{_origin(fr.placement)}</joint>')
    lines.append('</robot>')
    return '\n'.join(lines) + '\n'
