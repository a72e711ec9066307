"""The fixed-layout path of the CDR codec: what it reads equals the field-by-field reader's,
and nothing but the stamp and the floats is ever taken from the cache."""
import struct

import numpy as np
import pytest
from rclpy.serialization import serialize_message

from flexarm_msgs_py import cdr
from flexarm_msgs_py.cdr import (
    decode_imu,
    decode_joint_state,
    encode_imu,
    encode_joint_state,
    read_imu,
    read_joint_state,
)
from flexarm_msgs_py.cdr_layout import ImuLayout, JointStateLayout
from flexarm_msgs_py.convert import make_imu, make_joint_state, stamp_to_ns


def field_by_field(data: bytes):
    """The field-by-field reader alone (no layout cache)."""
    return read_joint_state(data)


def same_view(a, b) -> None:
    assert stamp_to_ns(a.header.stamp) == stamp_to_ns(b.header.stamp)
    assert a.header.frame_id == b.header.frame_id
    assert a.name == b.name
    for field in ('position', 'velocity', 'effort'):
        np.testing.assert_array_equal(getattr(a, field), getattr(b, field))


@pytest.mark.parametrize('names,lengths,frame', [
    ((), (0, 0, 0), ''),
    (('a',), (1, 0, 0), ''),
    (('j1', 'joint_2', 'x'), (3, 3, 3), 'tip_link'),
    (('αβ', 'q'), (0, 2, 0), 'frame_ü'),
])
def test_layout_offsets_match_the_field_by_field_reader(names, lengths, frame):
    rng = np.random.default_rng(1)
    arrays = [rng.normal(size=n) for n in lengths]
    data = JointStateLayout(frame, names, lengths).encode(1_765_000_000_123_456_789, arrays)
    layout = JointStateLayout(frame, names, lengths)
    assert layout.size == len(data) and layout.matches(data)
    sec, nanosec, read = layout.read(data)
    view = field_by_field(data)
    assert (view.header.stamp.sec, view.header.stamp.nanosec) == (sec, nanosec)
    assert view.name == tuple(names) and view.header.frame_id == frame
    for got, want, arr in zip(read, (view.position, view.velocity, view.effort), arrays):
        np.testing.assert_array_equal(got, want)
        np.testing.assert_array_equal(got, arr)


def test_the_second_sample_of_a_stream_is_read_by_offsets_with_its_own_values():
    names = ('joint1', 'joint2', 'joint3')
    first = encode_joint_state(names, 10, [1.0, 2.0, 3.0], [0.0] * 3, [0.0] * 3)
    second = encode_joint_state(names, 20, [4.0, 5.0, 6.0], [7.0] * 3, [8.0] * 3)
    decode_joint_state(first)
    assert cdr._JOINT_STATE_LAYOUTS.find(second) is not None
    view = decode_joint_state(second)
    same_view(view, field_by_field(second))
    view.position[0] = 99.0                  # a copy: the bytes are not touched
    assert decode_joint_state(second).position[0] == 4.0


def test_same_length_other_names_are_not_taken_from_the_cache():
    a = encode_joint_state(('joint1',), 1, [1.0])
    b = encode_joint_state(('joint2',), 2, [2.0])
    c = encode_joint_state(('joint1',), 3, None, [3.0])      # other array
    assert len(a) == len(b)
    decode_joint_state(a)
    for data in (b, c, a):
        same_view(decode_joint_state(data), field_by_field(data))


def test_garbage_in_padding_bytes_is_ignored():
    # Fast CDR leaves padding uninitialised: the layout compares only what the reader reads
    msg = make_joint_state(('j1', 'joint_2', 'x'), 5, [0.1, 0.2, 0.3], None, [4.0, 5.0, 6.0],
                           frame_id='tip')
    clean = bytearray(encode_joint_state(msg.name, 5, msg.position, None, msg.effort, 'tip'))
    layout = JointStateLayout('tip', msg.name, (3, 0, 3))
    covered = np.zeros(len(clean), bool)
    covered[4:12] = True
    for off, b in layout.checks:
        covered[off:off + len(b)] = True
    for off, n in zip(layout.arrays, layout.lengths):
        if off is not None:
            covered[off:off + 8 * n] = True
    assert not covered.all()                 # this case has padding to spoil
    for i in np.flatnonzero(~covered):
        clean[i] = 0xAA
    data = bytes(clean)
    decode_joint_state(data)
    assert cdr._JOINT_STATE_LAYOUTS.find(data) is not None
    same_view(decode_joint_state(data), field_by_field(data))


def test_rclpy_serialized_samples_take_the_fast_path_too():
    msg = make_joint_state(('a', 'bb'), 7, [1.0, 2.0], [3.0, 4.0], [5.0, 6.0])
    data = serialize_message(msg)
    decode_joint_state(data)
    assert cdr._JOINT_STATE_LAYOUTS.find(data) is not None
    msg.position = [9.0, 8.0]
    again = serialize_message(msg)
    np.testing.assert_array_equal(decode_joint_state(again).position, [9.0, 8.0])


def test_an_empty_string_sent_as_length_zero_stays_on_the_slow_path():
    decode_joint_state(encode_joint_state(('a',), 3, [1.0]))      # the canonical layout
    # frame_id '' written as length 0 (no NUL), so every later field sits 4 bytes earlier
    u32 = struct.Struct('<I').pack
    data = (cdr.CDR_LE + struct.pack('<iI', 0, 3) + u32(0) + u32(1) + u32(2) + b'a\0\0\0'
            + u32(1) + b'\0' * 4 + struct.pack('<d', 1.0) + u32(0) + u32(0))
    for _ in range(2):
        view = decode_joint_state(data)
        assert view.header.frame_id == '' and view.name == ('a',)
        np.testing.assert_array_equal(view.position, [1.0])
        assert cdr._JOINT_STATE_LAYOUTS.find(data) is None


def test_truncated_bytes_of_a_known_layout_are_still_refused():
    data = encode_joint_state(('joint1', 'joint2'), 1, [1.0, 2.0], [3.0, 4.0])
    decode_joint_state(data)
    with pytest.raises(cdr.MalformedMessageError):
        decode_joint_state(data[:-1])


@pytest.mark.parametrize('frame', ['', 'a', 'tip', 'tip_link_frame'])
def test_imu_layout_reads_what_rclpy_wrote(frame):
    data = serialize_message(make_imu(12, frame, [0.5, -1.0, 9.81], 0.01))
    first = decode_imu(data)
    assert cdr._IMU_LAYOUTS.find(data) is not None
    second = decode_imu(data)
    for view in (first, second, read_imu(data)):
        assert view.header.frame_id == frame
        acc = view.linear_acceleration
        assert (acc.x, acc.y, acc.z) == (0.5, -1.0, 9.81)
        np.testing.assert_array_equal(view.linear_acceleration_covariance,
                                      np.diag([0.01] * 3).ravel())
    assert ImuLayout(frame).size == len(encode_imu(12, frame, [0.5, -1.0, 9.81], 0.01))


def test_any_changed_byte_outside_stamp_floats_and_padding_leaves_the_fast_path():
    data = encode_joint_state(('ab', 'c'), 1, [1.0, 2.0], None, [3.0, 4.0], 'base')
    decode_joint_state(data)
    layout = cdr._JOINT_STATE_LAYOUTS.find(data)
    assert layout is not None
    for off, b in layout.checks:
        for i in range(off, off + len(b)):
            spoiled = bytearray(data)
            spoiled[i] ^= 0x01
            assert cdr._JOINT_STATE_LAYOUTS.find(bytes(spoiled)) is None, i
