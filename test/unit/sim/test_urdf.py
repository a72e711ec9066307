"""The generated minimal URDF parses and lists the actuated joints as revolute joints."""
import xml.etree.ElementTree as ET

from flexarm_nodes.models.kinematics import Chain, ChainJoint
from flexarm_nodes.sim.urdf import minimal_urdf


def test_chain_becomes_revolute_and_fixed_joints():
    chain = Chain((ChainJoint('j1', 'actuated', (0, 0, 0.1), (0, 0, 0), (0, 0, 1)),
                   ChainJoint('plane1', 'elastic', (0, 0, 0), (0, 0, 0), (0, 1, 0))),
                  tip_xyz=(0.5, 0, 0))
    root = ET.fromstring(minimal_urdf('arm', chain))
    kinds = {j.get('name'): j.get('type') for j in root.iter('joint')}
    assert kinds == {'j1': 'revolute', 'plane1': 'fixed', 'tip_fixed': 'fixed'}
    assert root.get('name') == 'arm'


def test_without_chain_joint_names_are_used():
    root = ET.fromstring(minimal_urdf('x', None, ('hub',)))
    assert [j.get('name') for j in root.iter('joint')] == ['hub', 'tip_fixed']


def test_the_default_frames_follow_the_minimal_urdf():
    """Plant.link_frames/fixed_frames' default (models/kinematics.chain_frames) names and
    places the frames as minimal_urdf does: pinocchio's FK of that URDF = the frame tree."""
    import numpy as np
    import pinocchio as pin

    from flexarm_nodes.models.kinematics import chain_frames, frame_transform
    from flexarm_nodes.sim.link_frames import FrameTree

    chain = Chain((ChainJoint('j1', 'actuated', (0, 0, 0.1), (0, 0, 0), (0, 0, 1)),
                   ChainJoint('j2', 'actuated', (0.2, 0, 0), (0.3, 0, 0), (0, 1, 0)),
                   ChainJoint('plane1', 'elastic', (0.1, 0, 0), (0, 0, 0), (0, 0, 1))),
                  tip_xyz=(0.5, 0, 0))
    q = np.array([0.7, -0.4])
    moving, fixed = chain_frames(chain, q)
    tree = FrameTree(frame_transform(*f) for f in moving + fixed)
    model = pin.buildModelFromXML(minimal_urdf('arm', chain))
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    for name in ('j1_link', 'j2_link', 'plane1_link', 'tip'):
        M = data.oMf[model.getFrameId(name)]
        R, p = tree.pose(name, 'base_link')
        np.testing.assert_allclose(p, M.translation, atol=1e-8)
        np.testing.assert_allclose(R, M.rotation, atol=1e-8)
