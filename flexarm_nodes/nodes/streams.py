"""Subscriptions to the contract's high-rate streams, taken serialized (no message objects)."""
from __future__ import annotations

from collections.abc import Callable

from flexarm_msgs_py.cdr import CDR_LE, DECODERS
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
