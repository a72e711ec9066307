"""decode_sample: the numpy codec for little-endian CDR, rclpy for anything else."""
import struct

import numpy as np
import pytest
from rclpy.serialization import serialize_message
from sensor_msgs.msg import JointState

from flexarm_msgs_py.cdr import JointStateView, decode_joint_state
from flexarm_msgs_py.convert import make_joint_state, read_joint_field
from flexarm_msgs_py.errors import MalformedMessageError
from flexarm_nodes.nodes.streams import LatestSample, decode_sample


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


class _Clock:
    def __init__(self) -> None:
        self.ns = 0

    def now(self):
        class _T:
            nanoseconds = self.ns
        return _T()


def _latest(clock=None) -> LatestSample:
    return LatestSample('joint_states', decode_joint_state, JointState, clock)


def test_latest_sample_is_none_before_the_first_arrival():
    assert _latest().latest() is None


def test_latest_sample_decodes_only_the_newest_and_only_once():
    clock = _Clock()
    latest = _latest(clock)
    for k in range(3):
        clock.ns = 100 + k
        latest.offer(serialize_message(make_joint_state(('a',), 10 + k, position=[float(k)])))
    view = latest.latest()
    assert latest.count == 3 and latest.received_ns == 102
    np.testing.assert_array_equal(read_joint_field(view, 'position', ('a',)), [2.0])
    assert latest.latest() is view             # cached until another sample arrives
    latest.offer(serialize_message(make_joint_state(('a',), 20, position=[5.0])))
    assert latest.latest() is not view and latest.stamp_ns == 20


def test_latest_sample_stamp_reads_the_header_of_big_endian_bytes_too():
    latest = _latest()
    latest.offer(big_endian_joint_state())
    assert latest.stamp_ns == 1_000_000_002


def test_latest_sample_that_does_not_decode_is_malformed():
    latest = _latest()
    latest.offer(b'\x07\x07')
    with pytest.raises(MalformedMessageError, match='joint_states'):
        latest.latest()
    with pytest.raises(MalformedMessageError, match='joint_states'):
        latest.stamp_ns  # noqa: B018 - the property raises
