"""URDF text of a finite-segment arm (for robot_description), written from its pinocchio model.

One URDF link per pinocchio body (the actuated links and every rigid segment of the elastic
links), revolute joints for the actuated joints (limits from the robot file) and for the
passive joints (named as the plant's ``elastic_names``, so a viewer can be fed their angles),
fixed joints for the tip and sensor frames. Loading it back with pinocchio reproduces the
mass matrix except for the armature (URDF has no rotor inertia field).
"""
from __future__ import annotations

from xml.sax.saxutils import quoteattr

import numpy as np
import pinocchio as pin

from flexarm_nodes.models.finite_segment import ArmModel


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


def arm_urdf(arm: ArmModel, limits: dict[str, tuple[float, float, float, float]] | None = None
             ) -> str:
    """URDF text. limits: joint name → (lower, upper, velocity, effort) for actuated joints."""
    model = arm.model
    limits = limits or {}
    body = ['base_link'] + list(arm.body_names)
    lines = ['<?xml version="1.0"?>', f'<robot name={quoteattr(model.name)}>',
             '  <link name="base_link"/>']
    passive = set(arm.passive_names)
    for i in range(1, model.njoints):
        lines.append(f'  <link name={quoteattr(body[i])}>{_inertial(model.inertias[i])}</link>')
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
