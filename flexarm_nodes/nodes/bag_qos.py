"""Conversions between rclpy QoS / type hashes and the bag core's value types."""
from __future__ import annotations

from flexarm_nodes.bag.interfaces import DURATION_INFINITE_NS, QosProfile

#: Durations at or beyond these are 'infinite' as middlewares report them (Fast DDS reports
#: 0x7FFFFFFF s + 0xFFFFFFFF ns in older versions, int64 max ns otherwise).
_INFINITE_FLOOR_NS = 0x7FFFFFFF * 1_000_000_000


def _ns(duration) -> int:
    ns = int(duration.nanoseconds)
    return DURATION_INFINITE_NS if ns >= _INFINITE_FLOOR_NS else ns


def from_rclpy(q) -> QosProfile:
    """QosProfile from an rclpy QoSProfile (e.g. TopicEndpointInfo.qos_profile)."""
    return QosProfile(
        history=q.history.name.lower(), depth=int(q.depth),
        reliability=q.reliability.name.lower(), durability=q.durability.name.lower(),
        deadline_ns=_ns(q.deadline), lifespan_ns=_ns(q.lifespan),
        liveliness=q.liveliness.name.lower(),
        liveliness_lease_duration_ns=_ns(q.liveliness_lease_duration),
        avoid_ros_namespace_conventions=bool(q.avoid_ros_namespace_conventions))


def to_rclpy(p: QosProfile):
    """rclpy QoSProfile for a QosProfile (history, depth, reliability, durability; the
    deadline/lifespan/liveliness policies are left at the RMW default, which matches any
    offer)."""
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

    def pick(enum, name: str):
        return enum[name.upper()] if name.upper() in enum.__members__ else \
            enum.SYSTEM_DEFAULT

    return QoSProfile(history=pick(HistoryPolicy, p.history), depth=max(1, int(p.depth)),
                      reliability=pick(ReliabilityPolicy, p.reliability),
                      durability=pick(DurabilityPolicy, p.durability))


def offer_for_playback(offers: tuple[QosProfile, ...], depth: int = 100):
    """rclpy QoSProfile the player offers: the recorded offer when all publishers agreed on
    reliability and durability, else reliable/volatile; depth at least `depth`."""
    if offers and len({(o.reliability, o.durability) for o in offers}) == 1:
        o = offers[0]
        return to_rclpy(QosProfile(history='keep_last', depth=max(depth, o.depth),
                                   reliability=o.reliability, durability=o.durability))
    return to_rclpy(QosProfile(history='keep_last', depth=depth))


def type_hash_text(value) -> str:
    """'RIHS01_<hex>' from an rclpy TypeHash (or '' when absent/unset)."""
    if value is None:
        return ''
    version = getattr(value, 'version', None)
    digest = getattr(value, 'value', None)
    if version == 1 and digest:
        return 'RIHS01_' + bytes(digest).hex()
    text = str(value)
    return text if text.startswith('RIHS01_') else ''


def message_class(type_name: str):
    """The rclpy message class for 'pkg/msg/Type' (ImportError/AttributeError/ValueError)."""
    import importlib

    parts = type_name.split('/')
    if len(parts) != 3:
        raise ValueError(f'{type_name!r} is not pkg/msg/Type')
    return getattr(importlib.import_module(f'{parts[0]}.{parts[1]}'), parts[2])
