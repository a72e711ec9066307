"""Subscriptions to the contract's high-rate streams, taken serialized (no message objects)."""
from __future__ import annotations

from collections.abc import Callable

from flexarm_msgs_py.cdr import CDR_LE, DECODERS, decode_joint_state, header_stamp_ns
from flexarm_msgs_py.errors import ContractError, MalformedMessageError
from flexarm_msgs_py.qos import topic_qos
from flexarm_msgs_py.topics import topic


def subscribe_stream(node, key: str, callback: Callable, on_bad: Callable[[str, Exception], None],
                     wanted: Callable[[], bool] | None = None):
    """Subscribe to contract topic `key`. JointState and Imu samples are taken serialized and
    decoded by flexarm_msgs_py.cdr into views the converters read like messages, less than
    half rclpy's per-sample cost with message objects (bench/rclpy_message_cost.py); other
    types arrive as message objects. A sample that does not decode goes to
    `on_bad(key, error)`; while `wanted()` is false samples are dropped before decoding (a
    law that does not read this topic right now)."""
    spec = topic(key)
    decode = DECODERS.get(spec.type)
    if decode is None:
        return node.create_subscription(spec.msg_class(), spec.name, callback, topic_qos(key))
    msg_class = spec.msg_class()

    def on_bytes(data: bytes) -> None:
        if wanted is not None and not wanted():
            return
        try:
            msg = decode_sample(data, key, decode, msg_class)
        except ContractError as err:
            on_bad(key, err)
            return
        callback(msg)
    return node.create_subscription(spec.msg_class(), spec.name, on_bytes, topic_qos(key),
                                    raw=True)


def decode_sample(data: bytes, what: str, decode: Callable, msg_class):
    """Little-endian CDR (what every ROS 2 middleware on x86 and ARM sends) through the numpy
    codec; any other encoding (big-endian CDR from an exotic peer, XCDR2) through rclpy's
    own deserializer, which knows them all. MalformedMessageError if neither can read it."""
    if data[:4] == CDR_LE:
        return decode(data, what)
    from rclpy.serialization import deserialize_message

    try:
        return deserialize_message(data, msg_class)
    except Exception as err:       # rclpy raises its RMWError for undecodable bytes
        raise MalformedMessageError(f'{what}: {len(data)} bytes rclpy cannot deserialize '
                                    f'either: {err}') from None


class LatestSample:
    """The latest sample of a JointState stream, kept serialized and decoded only when read.

    For a node that samples a 500 Hz stream at its own, lower rate (mpc_planner plans at
    20 Hz): each arriving sample costs a reference swap and, with `clock`, one clock reading
    (no message object, no decoding). :meth:`latest` decodes the newest sample once and
    returns the cached view until another arrives; :attr:`stamp_ns` reads only its header.
    """

    __slots__ = ('key', 'data', 'received_ns', 'count', '_clock', '_decode', '_msg_class',
                 '_view', '_view_of')

    def __init__(self, key: str, decode: Callable, msg_class, clock=None) -> None:
        self.key = key
        self.data: bytes | None = None
        self.received_ns = 0
        self.count = 0
        self._clock = clock
        self._decode = decode
        self._msg_class = msg_class
        self._view = None
        self._view_of: bytes | None = None

    def offer(self, data: bytes) -> None:
        """A sample arrived (the subscription callback)."""
        self.data = data
        self.count += 1
        if self._clock is not None:
            self.received_ns = self._clock.now().nanoseconds

    @property
    def stamp_ns(self) -> int:
        """Header stamp of the latest sample [ns] (MalformedMessageError if unreadable)."""
        if self.data is None:
            raise MalformedMessageError(f'{self.key}: no sample yet')
        if self.data[:4] == CDR_LE:
            return header_stamp_ns(self.data, self.key)
        msg = self.latest()
        return int(msg.header.stamp.sec) * 1_000_000_000 + int(msg.header.stamp.nanosec)

    def latest(self):
        """The latest sample decoded (a JointStateView, or a message object for a non-LE
        encoding); None before the first. MalformedMessageError if it does not decode."""
        data = self.data
        if data is None:
            return None
        if data is not self._view_of:
            self._view = decode_sample(data, self.key, self._decode, self._msg_class)
            self._view_of = data
        return self._view


def subscribe_latest(node, key: str, clock=None,
                     on_sample: Callable[[LatestSample], None] | None = None) -> LatestSample:
    """Subscribe to JointState contract topic `key` serialized, keeping only the latest
    sample (:class:`LatestSample`; `clock` stamps its arrival, e.g. the node's clock).
    `on_sample(latest)` (optional) runs after each arrival, before any decoding."""
    spec = topic(key)
    decode = DECODERS.get(spec.type)
    if decode is not decode_joint_state:
        raise ContractError(f'{key}: subscribe_latest takes JointState topics, not {spec.type}')
    latest = LatestSample(key, decode, spec.msg_class(), clock)

    def on_bytes(data: bytes) -> None:
        latest.offer(data)
        if on_sample is not None:
            on_sample(latest)
    node.create_subscription(spec.msg_class(), spec.name, on_bytes, topic_qos(key), raw=True)
    return latest


class PolledStream:
    """A JointState contract stream taken on demand: a DDS reader that no executor waits on
    (no callback, no wake-up, no clock reading per sample), history depth 1, so :meth:`poll`
    takes at most the newest sample. For a node that needs a 500 Hz stream only when it acts
    (mpc_planner's 50 Hz timer, the damping law's static strain at each strain sample): the
    per-sample cost is then Fast DDS's receive thread alone. The reader is a normal endpoint
    (publishers count it, remaps and the namespace apply). :attr:`latest` is the
    :class:`LatestSample` it fills; its `received_ns` is the clock at the poll that took it."""

    def __init__(self, node, key: str, clock=None) -> None:
        from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
        from rclpy.qos import HistoryPolicy

        spec = topic(key)
        decode = DECODERS.get(spec.type)
        if decode is not decode_joint_state:
            raise ContractError(f'{key}: PolledStream takes JointState topics, not {spec.type}')
        self._msg_class = spec.msg_class()
        qos = topic_qos(key)
        qos.history, qos.depth = HistoryPolicy.KEEP_LAST, 1
        with node.handle:
            self._handle = _rclpy.Subscription(node.handle, self._msg_class,
                                               node.resolve_topic_name(spec.name),
                                               qos.get_c_qos_profile())
        self.latest = LatestSample(key, decode, self._msg_class, clock)

    def poll(self) -> bool:
        """Take what arrived since the last poll; True if a new sample is now the latest."""
        data = None
        with self._handle:
            while (taken := self._handle.take_message(self._msg_class, True)) is not None:
                data = taken[0]
        if data is None:
            return False
        self.latest.offer(data)
        return True

    def destroy(self) -> None:
        self._handle.destroy_when_not_in_use()
