"""decode_sample: the numpy codec for little-endian CDR, rclpy for anything else."""
import struct

import numpy as np
import pytest
from rclpy.serialization import serialize_message
from sensor_msgs.msg import JointState

from flexarm_msgs_py.cdr import JointStateView, decode_joint_state
from flexarm_msgs_py.convert import make_joint_state, read_joint_field
from flexarm_msgs_py.errors import MalformedMessageError
from flexarm_nodes.nodes.streams import decode_sample


def big_endian_joint_state() -> bytes:
    """JointState{stamp 1 s 2 ns, name ['a'], position [1.5]} in big-endian CDR."""
    return (b'\x00\x00\x00\x00' + struct.pack('>iI', 1, 2) + struct.pack('>I', 1) + b'\x00'
            + b'\x00' * 3 + struct.pack('>I', 1) + struct.pack('>I', 2) + b'a\x00' + b'\x00' * 2
            + struct.pack('>I', 1) + struct.pack('>d', 1.5) + struct.pack('>II', 0, 0))


def test_little_endian_goes_through_the_numpy_codec():
    data = serialize_message(make_joint_state(('a',), 3, position=[2.0]))
    msg = decode_sample(data, 'js', decode_joint_state, JointState)
    assert isinstance(msg, JointStateView)
    np.testing.assert_array_equal(read_joint_field(msg, 'position', ('a',)), [2.0])


def test_big_endian_falls_back_to_rclpy():
    msg = decode_sample(big_endian_joint_state(), 'js', decode_joint_state, JointState)
    assert isinstance(msg, JointState)
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == (1, 2)
    np.testing.assert_array_equal(read_joint_field(msg, 'position', ('a',)), [1.5])


@pytest.mark.parametrize('data', [b'\x00\x01\x00\x00\x01', b'\x00\x00\x00\x00\x01',
                                  b'\x07\x07'])
def test_bytes_nobody_can_read_are_malformed(data):
    with pytest.raises(MalformedMessageError, match='js'):
        decode_sample(data, 'js', decode_joint_state, JointState)
