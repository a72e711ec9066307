"""The frame tree plant_sim publishes (/tf, /tf_static) against the plants' own kinematics."""
from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from flexarm_msgs_py.values import FrameTransform
from flexarm_nodes.models.kinematics import axis_angle, quaternion_matrix, quaternion_xyzw
from flexarm_nodes.models.registry import build_plant
from flexarm_nodes.paths import shipped_robots
from flexarm_nodes.sim.link_frames import (
    FrameError,
    FrameTree,
    SimTimeRate,
    moving_frames,
    static_frames,
)

TIP = {'tudora3': 'forearm_tip', 'piezo_link': 'link_tip', 'fem_link': 'link_tip',
       'ind6': 'flange_tip'}


def deflected(robot: str):
    """The plant at a pose away from zero, every elastic coordinate displaced."""
    plant = build_plant(robot)
    q = np.zeros(plant.n_joints)
    q[:3] = [0.3, -0.7, 1.1][:plant.n_joints]
    plant.reset(q)
    rest = plant.elastic_state()[0] if robot == 'tudora3' else np.zeros(
        len(plant.elastic_names))
    plant.set_elastic_state(rest + 0.02)
    return plant


def tree(plant, prefix: str = '') -> FrameTree:
    return FrameTree(static_frames(plant, 'world', prefix) + moving_frames(plant, prefix))


def test_every_shipped_robot_has_a_tip_frame():
    assert set(TIP) == set(shipped_robots())


@pytest.mark.parametrize('robot', sorted(TIP))
def test_the_tip_composed_from_the_frames_is_the_plants_deflected_tip(robot):
    plant = deflected(robot)
    _, p = tree(plant).pose(TIP[robot], 'world')
    tip = plant.arm_polylines()[-1][-1]     # the plant's own FK (what arm_markers draw)
    np.testing.assert_allclose(p, tip, atol=1e-12)
    plant.set_elastic_state(np.zeros(len(plant.elastic_names)))
    assert np.linalg.norm(tree(plant).pose(TIP[robot], 'world')[1] - p) > 1e-3


def test_tudora3_publishes_every_segment_and_every_urdf_link_is_connected():
    plant = deflected('tudora3')
    children = {f.child for f in plant.link_frames()}
    assert {'upper_arm_seg1', 'upper_arm_seg5', 'forearm_seg5'} <= children
    assert len(children) == 13
    model = pin.buildModelFromXML(plant.urdf())
    links = {f.name for f in model.frames if f.type == pin.FrameType.BODY}
    t = tree(plant)
    for link in links | {'forearm_tip', 'tip_accel', 'upper_arm_tip'}:
        t.pose(link, 'world')           # raises if the chain is broken


def test_the_urdf_fed_the_full_joint_state_gives_the_published_tip_pose():
    """What a robot_state_publisher would compute from robot_description and
    joint_states_full equals /tf."""
    plant = deflected('tudora3')
    model = pin.buildModelFromXML(plant.urdf())
    data = model.createData()
    names, q, _v = plant.description_joint_state()
    assert set(names) == set(model.names[1:]) and set(plant.elastic_names) < set(names)
    x = np.zeros(model.nq)
    for n, v in zip(names, q):
        x[model.joints[model.getJointId(n)].idx_q] = v
    pin.framesForwardKinematics(model, data, x)
    M = data.oMf[model.getFrameId('forearm_tip')]
    R, p = tree(plant).pose('forearm_tip', 'world')
    np.testing.assert_allclose(p, M.translation, atol=1e-8)   # URDF numbers: 9 digits
    np.testing.assert_allclose(R, M.rotation, atol=1e-8)


def test_frame_prefix_applies_to_every_frame_but_the_world():
    plant = deflected('tudora3')
    frames = static_frames(plant, 'world', 'arm2/') + moving_frames(plant, 'arm2/')
    assert frames[0].parent == 'world' and frames[0].child == 'arm2/base_link'
    assert all(f.child.startswith('arm2/') for f in frames)
    assert all(f.parent.startswith('arm2/') for f in frames[1:])
    _, p = tree(plant, 'arm2/').pose('arm2/forearm_tip', 'world')
    np.testing.assert_allclose(p, plant.arm_polylines()[-1][-1], atol=1e-12)


def test_a_broken_chain_names_the_frame():
    t = FrameTree([FrameTransform('world', 'a', (0, 0, 0), (0, 0, 0, 1))])
    with pytest.raises(FrameError, match="frame 'b' has no parent toward 'world'"):
        t.pose('b', 'world')


@pytest.mark.parametrize('axis,angle', [((0, 0, 1), 0.3), ((1, 0, 0), np.pi),
                                        ((0, 1, 0), np.pi), ((1, 1, 1), 2.5),
                                        ((0, 1, -1), -3.0), ((1, 0, 0), 0.0)])
def test_quaternion_round_trip(axis, angle):
    R = axis_angle(axis, angle)
    q = quaternion_xyzw(R)
    assert abs(np.linalg.norm(q) - 1) < 1e-12 and q[3] >= 0
    np.testing.assert_allclose(quaternion_matrix(q), R, atol=1e-12)
    assert abs(abs(float(pin.Quaternion(R).coeffs() @ np.array(q))) - 1.0) < 1e-12


def test_sim_time_rate_picks_every_tenth_500hz_sample_at_50hz():
    gate = SimTimeRate(50.0)
    due = [k for k in range(100) if gate.due(k * 2_000_000)]
    assert due == list(range(0, 100, 10))


def test_sim_time_rate_keeps_the_average_rate_when_it_does_not_divide_the_samples():
    gate = SimTimeRate(30.0)            # 33.3 ms on a 2 ms grid
    stamps = [k * 2_000_000 for k in range(1500) if gate.due(k * 2_000_000)]
    assert set(np.diff(stamps)) == {32_000_000, 34_000_000}
    assert len(stamps) == 90            # 3 s at 30 Hz


def test_sim_time_rate_zero_is_off():
    gate = SimTimeRate(0.0)
    assert not any(gate.due(k * 2_000_000) for k in range(100))


@pytest.mark.parametrize('robot', sorted(TIP))
def test_the_frames_cover_every_urdf_link_and_the_joint_state_every_movable_joint(robot):
    import xml.etree.ElementTree as ET

    plant = deflected(robot)
    urdf = ET.fromstring(plant.urdf())
    links = {lk.get('name') for lk in urdf.iter('link')}
    children = {f.child for f in static_frames(plant, 'world') + moving_frames(plant)}
    assert links <= children | {'base_link'}
    assert children - links <= {TIP[robot]}          # the LTI robots' deflected tip
    movable = {j.get('name') for j in urdf.iter('joint') if j.get('type') != 'fixed'}
    names, q, v = plant.description_joint_state()
    assert set(names) == movable and len(q) == len(v) == len(names)
