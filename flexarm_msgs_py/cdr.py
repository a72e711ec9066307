"""Serialized (CDR) form of the contract's high-rate messages, without rclpy's message objects.

The 500 Hz cascade exchanges JointState and Imu messages. rclpy turns each received sample
into a Python message object field by field (and each published one back), which costs
more than the control law itself. A node that subscribes with ``raw=True`` gets the
serialized bytes instead; :func:`decode_joint_state` / :func:`decode_imu` read them with
numpy into light *views* (name tuple, float64 arrays) whose attributes mirror the
message's (``msg.header.stamp.sec``, ``msg.name``, ``msg.position`` …), so the converters
in :mod:`flexarm_msgs_py.convert` take either. :func:`encode_joint_state` writes bytes
that ``Publisher.publish`` sends as they are.

Format: the OMG CDR encoding ROS 2 uses on the wire: a 4-byte encapsulation header
(``00 01 00 00``, little-endian CDR), then the fields in declaration order, each primitive
aligned to its size relative to the byte after the header; a string is a uint32 length
counting its NUL terminator, the bytes, NUL; a sequence a uint32 count then its elements.
(``test/unit/msgs/test_cdr.py`` checks both directions against rclpy's own serializer.)
Only little-endian CDR is read here, what every ROS 2 middleware sends on x86 and ARM; the
nodes hand anything else to rclpy's deserializer (flexarm_nodes/nodes/streams.py).
No ROS import here: this module is usable from the ROS-free core and from bag tools.
"""
from __future__ import annotations

import functools
from collections.abc import Sequence

import numpy as np

from flexarm_msgs_py.cdr_layout import (
    CDR_LE,
    F64,
    NS_PER_S,
    STAMP,
    U32,
    ImuLayout,
    JointStateLayout,
    LayoutCache,
)
from flexarm_msgs_py.errors import MalformedMessageError

CDR_BE = b'\x00\x00\x00\x00'


class Stamp:
    """builtin_interfaces/Time look-alike."""

    __slots__ = ('sec', 'nanosec')

    def __init__(self, sec: int, nanosec: int) -> None:
        self.sec, self.nanosec = sec, nanosec


class Header:
    """std_msgs/Header look-alike."""

    __slots__ = ('stamp', 'frame_id')

    def __init__(self, stamp: Stamp, frame_id: str) -> None:
        self.stamp, self.frame_id = stamp, frame_id


class JointStateView:
    """A decoded sensor_msgs/JointState: name (tuple of str) and float64 arrays."""

    __slots__ = ('header', 'name', 'position', 'velocity', 'effort')

    def __init__(self, header, name, position, velocity, effort) -> None:
        self.header, self.name = header, name
        self.position, self.velocity, self.effort = position, velocity, effort


class Vector3:
    """geometry_msgs/Vector3 look-alike."""

    __slots__ = ('x', 'y', 'z')

    def __init__(self, x: float, y: float, z: float) -> None:
        self.x, self.y, self.z = x, y, z


class ImuView:
    """A decoded sensor_msgs/Imu: header, linear_acceleration and its covariance."""

    __slots__ = ('header', 'linear_acceleration', 'linear_acceleration_covariance')

    def __init__(self, header, linear_acceleration, covariance) -> None:
        self.header, self.linear_acceleration = header, linear_acceleration
        self.linear_acceleration_covariance = covariance


class _Reader:
    """Cursor over CDR bytes; offsets are relative to the end of the encapsulation header."""

    __slots__ = ('buf', 'pos', 'what')

    def __init__(self, data: bytes, what: str) -> None:
        if len(data) < 4:
            raise MalformedMessageError(f'{what}: {len(data)} bytes, shorter than the '
                                        'CDR encapsulation header')
        if data[:4] != CDR_LE:
            kind = 'big-endian CDR' if data[:4] == CDR_BE else f'header {data[:4].hex()}'
            raise MalformedMessageError(f'{what}: {kind} is not supported; expected '
                                        'little-endian CDR (00 01 00 00)')
        self.buf = memoryview(data)[4:]
        self.pos = 0
        self.what = what

    def _need(self, n: int) -> None:
        if self.pos + n > len(self.buf):
            raise MalformedMessageError(f'{self.what}: truncated at byte {self.pos + 4} '
                                        f'(needs {n} more of {len(self.buf) + 4})')

    def align(self, n: int) -> None:
        self.pos += -self.pos % n

    def u32(self) -> int:
        self.align(4)
        self._need(4)
        (v,) = U32.unpack_from(self.buf, self.pos)
        self.pos += 4
        return v

    def stamp(self) -> Stamp:
        self.align(4)
        self._need(8)
        sec, nanosec = STAMP.unpack_from(self.buf, self.pos)
        self.pos += 8
        return Stamp(sec, nanosec)

    def string(self) -> str:
        n = self.u32()
        if n == 0:          # some writers send an empty string as length 0
            return ''
        self._need(n)
        raw = self.buf[self.pos:self.pos + n - 1]
        self.pos += n
        try:
            return str(raw, 'utf-8')
        except UnicodeDecodeError:
            raise MalformedMessageError(f'{self.what}: a string is not valid UTF-8') from None

    def strings(self) -> tuple[str, ...]:
        return tuple(self.string() for _ in range(self.u32()))

    def f64_array(self, n: int) -> np.ndarray:
        self.align(8)
        self._need(8 * n)
        arr = np.frombuffer(self.buf, F64, n, self.pos).copy()   # writable, owns its data
        self.pos += 8 * n
        return arr

    def f64_seq(self) -> np.ndarray:
        n = self.u32()
        if n == 0:
            return np.empty(0)
        return self.f64_array(n)

    def header(self) -> Header:
        stamp = self.stamp()
        return Header(stamp, self.string())


def header_stamp_ns(data: bytes, what: str = 'message') -> int:
    """The header stamp [ns] of a serialized message that starts with a std_msgs/Header
    (JointState, Imu, DiagnosticArray, ...), read without decoding the rest."""
    stamp = _Reader(data, what).stamp()
    return stamp.sec * NS_PER_S + stamp.nanosec


def decode_joint_state(data: bytes, what: str = 'JointState') -> JointStateView:
    """A JointState view of CDR bytes (its arrays are copies); MalformedMessageError when
    the bytes are not a JointState. A stream's layout seen before is read by offsets
    (cdr_layout.py), anything else by :func:`read_joint_state`, which teaches the layout."""
    layout = _JOINT_STATE_LAYOUTS.find(data) if type(data) is bytes else None
    if layout is not None:
        sec, nanosec, (pos, vel, eff) = layout.read(data)
        return JointStateView(Header(Stamp(sec, nanosec), layout.frame_id), layout.names,
                              pos, vel, eff)
    view = read_joint_state(data, what)
    if type(data) is bytes:
        _JOINT_STATE_LAYOUTS.learn(data, view.header.frame_id, view.name,
                                   (view.position.size, view.velocity.size, view.effort.size))
    return view


def read_joint_state(data: bytes, what: str = 'JointState') -> JointStateView:
    """:func:`decode_joint_state` field by field, without the layout cache."""
    r = _Reader(data, what)
    header = r.header()
    names = r.strings()
    return JointStateView(header, names, r.f64_seq(), r.f64_seq(), r.f64_seq())


def encode_joint_state(names: Sequence[str], stamp_ns: int, position=None, velocity=None,
                       effort=None, frame_id: str = '') -> bytes:
    """CDR bytes of a JointState (fields given as None are empty)."""
    arrays = (_f64(position), _f64(velocity), _f64(effort))
    layout = _JOINT_STATE_LAYOUTS.get(frame_id, tuple(names),
                                      (arrays[0].size, arrays[1].size, arrays[2].size))
    return layout.encode(stamp_ns, arrays)


def _f64(values) -> np.ndarray:
    if values is None:
        return _EMPTY
    return np.ascontiguousarray(values, dtype=F64).reshape(-1)


def decode_imu(data: bytes, what: str = 'Imu') -> ImuView:
    """An Imu view (linear acceleration and its covariance) of CDR bytes."""
    layout = _IMU_LAYOUTS.find(data) if type(data) is bytes else None
    if layout is not None:
        sec, nanosec, (x, y, z), cov = layout.read(data)
        return ImuView(Header(Stamp(sec, nanosec), layout.frame_id),
                       Vector3(float(x), float(y), float(z)), cov)
    view = read_imu(data, what)
    if type(data) is bytes:
        _IMU_LAYOUTS.learn(data, view.header.frame_id)
    return view


def read_imu(data: bytes, what: str = 'Imu') -> ImuView:
    """:func:`decode_imu` field by field, without the layout cache."""
    r = _Reader(data, what)
    header = r.header()
    r.f64_array(ImuLayout.FLOATS_BEFORE_ACCEL)
    x, y, z = r.f64_array(3)
    return ImuView(header, Vector3(float(x), float(y), float(z)), r.f64_array(9))


def encode_imu(stamp_ns: int, frame_id: str, linear_acceleration,
               accel_variance: float = 0.0) -> bytes:
    """CDR bytes of the Imu `convert.make_imu` builds: linear acceleration with a diagonal
    covariance; orientation and angular velocity unknown (their covariance[0] = -1)."""
    accel = np.ascontiguousarray(linear_acceleration, dtype=F64).reshape(3)
    return _IMU_LAYOUTS.get(frame_id).encode(stamp_ns, accel,
                                             _diagonal_covariance(float(accel_variance)))


def _imu_unknown() -> bytes:
    """Orientation (the message's default quaternion), its covariance, angular velocity and
    its covariance, with covariance[0] = -1: 'not measured' (sensor_msgs/Imu)."""
    unknown = np.zeros(9)
    unknown[0] = -1.0
    return np.concatenate([[0.0, 0.0, 0.0, 1.0], unknown, np.zeros(3), unknown]).astype(
        F64).tobytes()


IMU_UNKNOWN = _imu_unknown()
_EMPTY = np.empty(0, dtype=F64)
# layouts seen (encoded or decoded) in this process: a process has a handful of streams
_JOINT_STATE_LAYOUTS = LayoutCache(JointStateLayout)
_IMU_LAYOUTS = LayoutCache(lambda frame_id: ImuLayout(frame_id, IMU_UNKNOWN))


class TfLayout:
    """The CDR layout of a tf2_msgs/TFMessage with the transforms `pairs` (parent, child),
    in order: a sequence of geometry_msgs/TransformStamped (header stamp and frame_id,
    child_frame_id, translation x y z, rotation x y z w). The names fix every offset; a
    sample writes its stamp and 7 float64 per transform into a copy of the template."""

    __slots__ = ('pairs', 'template', 'stamp_at', 'floats_at')

    def __init__(self, pairs: Sequence[tuple[str, str]]) -> None:
        self.pairs = tuple(pairs)
        body = bytearray(U32.pack(len(self.pairs)))
        stamp_at, floats_at = [], []

        def string(text: str) -> None:
            body.extend(b'\0' * (-len(body) % 4))
            b = text.encode('utf-8')
            body.extend(U32.pack(len(b) + 1) + b + b'\0')

        for parent, child in self.pairs:
            body.extend(b'\0' * (-len(body) % 4))
            stamp_at.append(4 + len(body))
            body.extend(bytes(8))
            string(parent)
            string(child)
            body.extend(b'\0' * (-len(body) % 8))
            floats_at.append(4 + len(body))
            body.extend(bytes(56))
        self.template = CDR_LE + bytes(body)
        self.stamp_at, self.floats_at = tuple(stamp_at), tuple(floats_at)

    def encode(self, stamp_ns: int, values: np.ndarray) -> bytes:
        """values: (n, 7) float64 rows (x, y, z, qx, qy, qz, qw), one per pair."""
        buf = bytearray(self.template)
        stamp = STAMP.pack(*divmod(int(stamp_ns), NS_PER_S))
        rows = np.ascontiguousarray(values, dtype=F64).reshape(len(self.pairs), 7)
        for at, f_at, row in zip(self.stamp_at, self.floats_at, rows):
            buf[at:at + 8] = stamp
            buf[f_at:f_at + 56] = row.tobytes()
        return bytes(buf)


@functools.lru_cache(maxsize=16)
def tf_layout(pairs: tuple[tuple[str, str], ...]) -> TfLayout:
    """The (cached) layout of a TFMessage with these (parent, child) pairs."""
    return TfLayout(pairs)


def encode_tf_message(stamp_ns: int, pairs: Sequence[tuple[str, str]], values) -> bytes:
    """CDR bytes of a TFMessage: transform k = pairs[k] with values[k] = (x, y, z, qx, qy,
    qz, qw), every header stamped `stamp_ns`."""
    return tf_layout(tuple(pairs)).encode(stamp_ns, values)


@functools.lru_cache(maxsize=16)
def _diagonal_covariance(variance: float) -> bytes:
    return np.diag(np.full(3, variance)).astype(F64).reshape(-1).tobytes()


DECODERS = {
    'sensor_msgs/msg/JointState': decode_joint_state,
    'sensor_msgs/msg/Imu': decode_imu,
}
