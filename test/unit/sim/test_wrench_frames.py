"""A WrenchStamped is read in its header frame: a link-frame wrench acts as its rotation into
the world frame; 'world' or '' = world frame at the last link's tip."""
from __future__ import annotations

import numpy as np
import pytest

from flexarm_msgs_py.values import Wrench
from flexarm_nodes.models.kinematics import Chain, ChainJoint
from flexarm_nodes.sim.wrench_frames import link_rotations, to_world

# planar arm: a yaw joint, then an elastic link in the x-y plane
CHAIN = Chain((ChainJoint('hub', 'actuated', (0, 0, 0), (0, 0, 0), (0, 0, 1)),
               ChainJoint('link_plane', 'elastic', (0.1, 0, 0), (0, 0, 0), (0, 0, 1))))
LINKS = ('hub', 'link')


def test_link_frame_force_is_rotated_by_the_joint_angle():
    w = Wrench('link', np.array([0.0, 1.0, 0.0]), np.array([0.0, 0.0, 0.2]), frame='link')
    (out,) = to_world([w], CHAIN, LINKS, [np.pi / 2])
    # the link's y axis (transverse) points along world -x at 90°; z is unchanged
    assert out.force == pytest.approx([-1.0, 0.0, 0.0])
    assert out.torque == pytest.approx([0.0, 0.0, 0.2])
    assert out.link == 'link' and out.frame == ''


def test_world_frame_wrench_is_unchanged():
    w = Wrench('link', np.array([0.0, 1.0, 0.0]), np.zeros(3))
    (out,) = to_world([w], CHAIN, LINKS, [1.0])
    assert out is w


def test_rigid_links_pair_with_their_joint():
    rots = link_rotations(CHAIN, LINKS, [0.3])
    assert rots['hub'] == pytest.approx(rots['link'])
    assert rots['hub'] @ np.array([1.0, 0, 0]) == pytest.approx([np.cos(0.3), np.sin(0.3), 0])


def test_tudora3_forearm_frame_follows_joints_2_and_3():
    from flexarm_nodes.models.registry import build_plant

    p = build_plant('tudora3')
    chain, q = p.kinematics(), np.array([0.4, 0.3, 0.5])
    rots = link_rotations(chain, p.link_names, q)
    axes = {j.name: np.asarray(j.axis, float) for j in chain.joints}
    # the forearm frame's rotation = joint1 ∘ joint2 ∘ joint3 (zero origin rotations)
    from flexarm_nodes.models.kinematics import axis_angle

    expect = axis_angle(axes['joint1'], q[0]) @ axis_angle(axes['joint2'], q[1]) @ \
        axis_angle(axes['joint3'], q[2])
    assert rots['forearm'] == pytest.approx(expect)


def _response(wrench: Wrench, q0: float) -> np.ndarray:
    from flexarm_nodes.models.registry import build_plant
    from flexarm_nodes.sim.config import SimConfig
    from flexarm_nodes.sim.loop import SimLoop

    plant = build_plant('piezo_link')
    plant.reset([q0])
    loop = SimLoop(plant, SimConfig(command_timeout=0.0))
    loop.disturb(wrench, start=0.0)
    return np.array([loop.advance().strain for _ in range(30)])


def test_sim_applies_a_link_frame_push_as_the_rotated_world_push():
    q0 = 1.2
    R = link_rotations(build_chain(), LINKS, [q0])['link']
    local = np.array([0.0, 0.5, 0.0])
    in_link = _response(Wrench('link', local, np.zeros(3), frame='link'), q0)
    in_world = _response(Wrench('link', R @ local, np.zeros(3)), q0)
    assert np.abs(in_link).max() > 0
    assert in_link == pytest.approx(in_world, rel=1e-9, abs=1e-12)
    # the same components read in the world frame push another way
    assert not np.allclose(_response(Wrench('link', local, np.zeros(3)), q0), in_link)


def build_chain() -> Chain:
    from flexarm_nodes.models.registry import build_plant

    return build_plant('piezo_link').kinematics()
