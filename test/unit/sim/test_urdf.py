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
