"""Value types shared by the bag writer, reader, recorder and player."""
from __future__ import annotations

from dataclasses import dataclass, field

from flexarm_nodes.bag.errors import BagFormatError

#: RMW_DURATION_INFINITE (int64 max nanoseconds), as rosbag2 writes it: sec 9223372036,
#: nsec 854775807.
DURATION_INFINITE_NS = 2**63 - 1

_HISTORY = ('system_default', 'keep_last', 'keep_all', 'unknown')
_RELIABILITY = ('system_default', 'reliable', 'best_effort', 'unknown', 'best_available')
_DURABILITY = ('system_default', 'transient_local', 'volatile', 'unknown', 'best_available')
_LIVELINESS = ('system_default', 'automatic', 'manual_by_topic', 'unknown', 'best_available')


def _time_dict(ns: int) -> dict[str, int]:
    return {'sec': int(ns) // 1_000_000_000, 'nsec': int(ns) % 1_000_000_000}


def _time_ns(value: object, what: str) -> int:
    if not isinstance(value, dict) or 'sec' not in value or 'nsec' not in value:
        raise BagFormatError(f'QoS {what}: expected {{sec, nsec}}, got {value!r}')
    return int(value['sec']) * 1_000_000_000 + int(value['nsec'])


def _policy(value: object, names: tuple[str, ...], what: str) -> str:
    """Policy name from a v9 string or a pre-v9 integer enum value."""
    if isinstance(value, bool):
        raise BagFormatError(f'QoS {what} = {value!r}: expected one of {", ".join(names)}')
    if isinstance(value, int):
        if 0 <= value < len(names):
            return names[value]
        return 'unknown'
    text = str(value).lower()
    if text not in names:
        raise BagFormatError(f'QoS {what} = {value!r}: expected one of {", ".join(names)}')
    return text


@dataclass(frozen=True)
class QosProfile:
    """A QoS profile as rosbag2 stores it (``offered_qos_profiles`` entries, version 9).

    Durations are int64 nanoseconds; :data:`DURATION_INFINITE_NS` means infinite, 0 means
    unspecified (the RMW default).
    """

    history: str = 'keep_last'
    depth: int = 100
    reliability: str = 'reliable'
    durability: str = 'volatile'
    deadline_ns: int = DURATION_INFINITE_NS
    lifespan_ns: int = DURATION_INFINITE_NS
    liveliness: str = 'automatic'
    liveliness_lease_duration_ns: int = DURATION_INFINITE_NS
    avoid_ros_namespace_conventions: bool = False

    def to_dict(self) -> dict:
        """The rosbag2 v9 YAML mapping (policies as strings, durations as {sec, nsec})."""
        return {
            'history': self.history,
            'depth': int(self.depth),
            'reliability': self.reliability,
            'durability': self.durability,
            'deadline': _time_dict(self.deadline_ns),
            'lifespan': _time_dict(self.lifespan_ns),
            'liveliness': self.liveliness,
            'liveliness_lease_duration': _time_dict(self.liveliness_lease_duration_ns),
            'avoid_ros_namespace_conventions': bool(self.avoid_ros_namespace_conventions),
        }

    @classmethod
    def from_dict(cls, d: object) -> QosProfile:
        """Parse one rosbag2 QoS mapping (v9 strings or older integer enums).

        Raises BagFormatError naming the bad field.
        """
        if not isinstance(d, dict):
            raise BagFormatError(f'QoS profile: expected a mapping, got {d!r}')
        try:
            return cls(
                history=_policy(d['history'], _HISTORY, 'history'),
                depth=int(d['depth']),
                reliability=_policy(d['reliability'], _RELIABILITY, 'reliability'),
                durability=_policy(d['durability'], _DURABILITY, 'durability'),
                deadline_ns=_time_ns(d['deadline'], 'deadline'),
                lifespan_ns=_time_ns(d['lifespan'], 'lifespan'),
                liveliness=_policy(d['liveliness'], _LIVELINESS, 'liveliness'),
                liveliness_lease_duration_ns=_time_ns(d['liveliness_lease_duration'],
                                                      'liveliness_lease_duration'),
                avoid_ros_namespace_conventions=bool(d['avoid_ros_namespace_conventions']),
            )
        except KeyError as err:
            raise BagFormatError(f'QoS profile: missing key {err.args[0]!r}') from None
        except (TypeError, ValueError) as err:
            raise BagFormatError(f'QoS profile: {err}') from None


@dataclass(frozen=True)
class TopicInfo:
    """One recorded topic.

    name: absolute topic name; type: ``pkg/msg/Type``; type_hash: ``RIHS01_<sha256 hex>``
    (empty when unknown); offered_qos: what the publishers offered when recording started.
    """

    name: str
    type: str
    serialization_format: str = 'cdr'
    offered_qos: tuple[QosProfile, ...] = field(default_factory=tuple)
    type_hash: str = ''


@dataclass(frozen=True)
class BagMessage:
    """One stored message: CDR bytes untouched, times in int64 nanoseconds.

    log_time: receive time (drives playback); publish_time: source time when known, else
    log_time; sequence: per-channel (or publisher) sequence number, 0 when unknown.
    """

    topic: str
    log_time: int
    publish_time: int
    data: bytes
    sequence: int = 0
