"""A minimal URDF for robot_description when the robot file ships none.

Built from the plant's undeformed kinematic chain: one link per joint, actuated joints as
revolute joints (their axis and origin), elastic joints (vibration planes) as fixed joints,
and a fixed 'tip' frame. Enough for RViz/Foxglove to show frames and for tools to read the
joint list; the deflected shape itself is on arm_markers.
"""
from __future__ import annotations

from xml.sax.saxutils import quoteattr

from flexarm_nodes.models.kinematics import Chain, chain_link_name


def _vec(v) -> str:
    return ' '.join(f'{float(x):.9g}' for x in v)


def minimal_urdf(name: str, chain: Chain | None, joint_names: tuple[str, ...] = ()) -> str:
    """URDF text for `chain` (or a chain of revolute z joints named `joint_names`)."""
    lines = ['<?xml version="1.0"?>', f'<robot name={quoteattr(name)}>',
             '  <link name="base_link"/>']
    parent = 'base_link'
    if chain is None:
        from flexarm_nodes.models.kinematics import ChainJoint

        joints = tuple(ChainJoint(j, 'actuated', (0.0, 0.0, 0.0), (0.0, 0.0, 0.0),
                                  (0.0, 0.0, 1.0)) for j in joint_names)
        tip = (0.0, 0.0, 0.0)
    else:
        joints, tip = chain.joints, chain.tip_xyz
    for j in joints:
        child = chain_link_name(j.name)
        kind = 'revolute' if j.kind == 'actuated' else 'fixed'
        lines.append(f'  <link name={quoteattr(child)}/>')
        lines.append(f'  <joint name={quoteattr(j.name)} type="{kind}">')
        lines.append(f'    <parent link={quoteattr(parent)}/><child link={quoteattr(child)}/>')
        lines.append(f'    <origin xyz="{_vec(j.xyz)}" rpy="{_vec(j.rpy)}"/>')
        if kind == 'revolute':
            lines.append(f'    <axis xyz="{_vec(j.axis)}"/>')
            lines.append('    <limit lower="-3.14159" upper="3.14159" effort="1000" '
                         'velocity="100"/>')
        lines.append('  </joint>')
        parent = child
    lines.append('  <link name="tip"/>')
    lines.append(f'  <joint name="tip_fixed" type="fixed"><parent link={quoteattr(parent)}/>'
                 f'<child link="tip"/><origin xyz="{_vec(tip)}" rpy="0 0 0"/></joint>')
    lines.append('</robot>')
    return '\n'.join(lines) + '\n'
