"""Fixtures for the bag tests: CDR bytes made by the independent rosbags serializer."""
from __future__ import annotations

import numpy as np
import pytest

JOINT_STATES = '/flexarm/joint_states'
STATUS = '/flexarm/status'


@pytest.fixture(scope='session')
def typestore():
    from rosbags.typesys import Stores, get_typestore

    return get_typestore(Stores.ROS2_JAZZY)


@pytest.fixture
def joint_state_cdr(typestore):
    """k → (CDR bytes of a JointState stamped k·2 ms with position k, log time ns)."""
    t = typestore.types
    js, hdr, stamp = (t['sensor_msgs/msg/JointState'], t['std_msgs/msg/Header'],
                      t['builtin_interfaces/msg/Time'])

    def make(k: int) -> tuple[bytes, int]:
        ns = k * 2_000_000
        msg = js(hdr(stamp(ns // 1_000_000_000, ns % 1_000_000_000), 'base'), ['j1', 'j2'],
                 np.array([k * 1.0, -k * 0.5]), np.zeros(2), np.zeros(2))
        return bytes(typestore.serialize_cdr(msg, js.__msgtype__)), ns

    return make


@pytest.fixture
def write_bag(joint_state_cdr):
    """Write `n` JointStates (and a status message every 100) to a bag at `path`."""
    from flexarm_nodes.bag.interfaces import QosProfile, TopicInfo
    from flexarm_nodes.bag.writer import BagWriter

    def write(path, n: int = 1000, **kwargs):
        with BagWriter(path, **kwargs) as w:
            w.add_topic(TopicInfo(JOINT_STATES, 'sensor_msgs/msg/JointState',
                                  offered_qos=(QosProfile(),)))
            for k in range(n):
                data, ns = joint_state_cdr(k)
                w.write(JOINT_STATES, data, ns, publish_time=ns + 1000, sequence=k + 1)
        return path

    return write
