"""The CDR codec of the high-rate messages against rclpy's own serializer, both directions."""
import math

import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from sensor_msgs.msg import Imu, JointState

from flexarm_msgs_py.cdr import (
    MalformedMessageError,
    decode_imu,
    decode_joint_state,
    encode_joint_state,
)
from flexarm_msgs_py.convert import (
    make_imu,
    make_joint_state,
    read_imu_accel,
    read_joint_field,
    stamp_to_ns,
)

# name lengths 1..4 and 0-3 values move every later field across alignment boundaries
CASES = [
    ((), None, None, None, ''),
    (('a',), [1.0], None, None, ''),
    (('ab', 'c'), [1.0, -2.5], [0.0, 3.0], [1e-300, -1e300], 'base'),
    (('j1', 'joint_2', 'x'), [0.1, 0.2, 0.3], None, [4.0, 5.0, 6.0], 'tip_link'),
    (('αβ', 'q'), None, [math.pi, -math.e], None, 'frame_ü'),
]
STAMPS = [0, 1, 1_999_999_999, 1_765_000_000_123_456_789]


@pytest.mark.parametrize('names,pos,vel,eff,frame', CASES)
@pytest.mark.parametrize('stamp', STAMPS)
def test_rclpy_reads_the_encoded_joint_state(names, pos, vel, eff, frame, stamp):
    # (not byte-equal: Fast CDR leaves its padding bytes uninitialised and its buffer longer)
    ours = encode_joint_state(names, stamp, pos, vel, eff, frame_id=frame)
    msg = make_joint_state(names, stamp, pos, vel, eff, frame_id=frame)
    assert deserialize_message(ours, JointState) == msg
    assert len(ours) <= len(serialize_message(msg))


@pytest.mark.parametrize('names,pos,vel,eff,frame', CASES)
def test_joint_state_decode_reads_what_rclpy_wrote(names, pos, vel, eff, frame):
    msg = make_joint_state(names, 1_234_567_890_123, pos, vel, eff, frame_id=frame)
    view = decode_joint_state(serialize_message(msg))
    assert stamp_to_ns(view.header.stamp) == 1_234_567_890_123
    assert view.header.frame_id == frame
    assert view.name == tuple(names)
    for field in ('position', 'velocity', 'effort'):
        np.testing.assert_array_equal(getattr(view, field), np.asarray(getattr(msg, field)))


def test_converters_take_views_and_messages_alike():
    msg = make_joint_state(('b', 'a'), 5, position=[2.0, 1.0])
    view = decode_joint_state(serialize_message(msg))
    for m in (msg, view):
        np.testing.assert_array_equal(read_joint_field(m, 'position', ('a', 'b')), [1.0, 2.0])


def test_imu_decode():
    msg = make_imu(3_000_000_007, 'tip', [0.5, -1.25, 9.81], accel_variance=0.04)
    msg.angular_velocity.y = 7.0
    view = decode_imu(serialize_message(msg))
    assert stamp_to_ns(view.header.stamp) == 3_000_000_007
    assert view.header.frame_id == 'tip'
    np.testing.assert_array_equal(read_imu_accel(view), [0.5, -1.25, 9.81])
    np.testing.assert_array_equal(view.linear_acceleration_covariance,
                                  np.asarray(msg.linear_acceleration_covariance))
    assert isinstance(Imu, type)


def test_non_finite_values_in_bytes_are_rejected_by_the_readers():
    view = decode_joint_state(encode_joint_state(('a',), 0, position=[math.nan]))
    with pytest.raises(ValueError, match=r'position\[0\] = nan is not finite'):
        read_joint_field(view, 'position', ('a',), what='position')


@pytest.mark.parametrize('cut', [0, 3, 4, 9, 20, -1])
def test_truncated_bytes_raise_a_contract_error(cut):
    data = encode_joint_state(('j1', 'j2'), 7, [1.0, 2.0], [3.0, 4.0], [5.0, 6.0])
    with pytest.raises(MalformedMessageError, match='JointState'):
        decode_joint_state(data[:cut])


def test_big_endian_and_garbage_headers_are_named():
    with pytest.raises(MalformedMessageError, match='big-endian'):
        decode_joint_state(b'\x00\x00\x00\x00' + b'\0' * 32)
    with pytest.raises(MalformedMessageError, match='header 07'):
        decode_imu(b'\x07\x01\x00\x00' + b'\0' * 400)


def test_a_huge_count_is_truncation_not_a_huge_allocation():
    data = bytearray(encode_joint_state(('a',), 0, position=[1.0]))
    # the name count sits right after the header (stamp 8 bytes + frame_id length 4 + NUL 1
    # → padded to 16): overwrite it with 2**31
    data[4 + 16:4 + 20] = (2 ** 31).to_bytes(4, 'little')
    with pytest.raises(MalformedMessageError, match='truncated'):
        decode_joint_state(bytes(data))


@pytest.mark.parametrize('frame', ['', 'tip', 'tip_accel_frame'])
def test_rclpy_reads_the_encoded_imu(frame):
    from flexarm_msgs_py.cdr import encode_imu

    msg = make_imu(3_000_000_007, frame, [0.5, -1.25, 9.81], accel_variance=0.04)
    assert deserialize_message(encode_imu(3_000_000_007, frame, [0.5, -1.25, 9.81], 0.04),
                               Imu) == msg


def test_header_stamp_of_any_stamped_message():
    from flexarm_msgs_py.cdr import header_stamp_ns

    for ns in STAMPS:
        assert header_stamp_ns(serialize_message(make_joint_state(('a',), ns, [1.0]))) == ns
        assert header_stamp_ns(serialize_message(make_imu(ns, 'tip', [0.0, 0.0, 1.0]))) == ns
    with pytest.raises(MalformedMessageError, match='truncated'):
        header_stamp_ns(b'\x00\x01\x00\x00\x01\x00')


@pytest.mark.parametrize('pairs', [(), (('world', 'base_link'),),
                                   (('base_link', 'a'), ('a', 'bcd'), ('bcd', 'αβ_ü'))])
@pytest.mark.parametrize('stamp', STAMPS)
def test_rclpy_reads_the_encoded_tf_message(pairs, stamp):
    from tf2_msgs.msg import TFMessage

    from flexarm_msgs_py.convert import make_tf_message, tf_message_bytes
    from flexarm_msgs_py.values import FrameTransform

    rng = np.random.default_rng(len(pairs))
    frames = [FrameTransform(p, c, tuple(rng.normal(size=3)), tuple(rng.normal(size=4)))
              for p, c in pairs]
    ours = tf_message_bytes(stamp, frames)
    assert deserialize_message(ours, TFMessage) == make_tf_message(stamp, frames)
