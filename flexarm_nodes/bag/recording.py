"""Recording logic, ROS-free: topic selection, QoS request, loss accounting, the session.

The recorder node (nodes/recorder.py) discovers topics, subscribes raw and hands every
message to :class:`RecordSession`; everything decided here is testable without ROS.

QoS request (as rosbag2's adapt_request_to_offers): RELIABLE only if every publisher offers
it, TRANSIENT_LOCAL only if every publisher offers it (so the subscription matches all of
them), KEEP_LAST with the recorder's depth (≥ 100).

Source time: for types whose first field is a ``std_msgs/Header`` or a
``builtin_interfaces/Time`` (JointState, Imu, DiagnosticArray, Clock, ...) the stamp is read
straight from the CDR bytes (offset 4: int32 sec, uint32 nanosec, in the encapsulation's byte
order) and becomes the message's publish_time; otherwise publish_time = log_time.
(rclpy's EventsExecutor cannot deliver message info to a callback, so the DDS source
timestamp and publication sequence number are not available to the recorder.)

Loss figures per topic, reported live on ``status``:
- ``lost``: the middleware's sample-lost events (samples the DDS reader knows it missed);
- ``gaps``: for a stream that is periodic in its stamps (≥ 16 recent stamp steps, 90 % of
  them within ±10 % of their median T), a step Δ > 1.5·T counts round(Δ/T) − 1 missing
  messages. A gap is a message the recorder did not get — lost on the way *or never
  published* (a node that skips samples under load shows up here too).
"""
from __future__ import annotations

import re
import struct
from collections import deque
from dataclasses import dataclass, field
from pathlib import Path

from flexarm_nodes.bag.interfaces import QosProfile, TopicInfo
from flexarm_nodes.bag.msgdefs import message_definition
from flexarm_nodes.bag.writer import BagWriter
from flexarm_nodes.errors import ConfigError

MIN_DEPTH = 100
_STAMP_TYPES = frozenset({'std_msgs/Header', 'Header', 'std_msgs/msg/Header',
                          'builtin_interfaces/Time', 'builtin_interfaces/msg/Time'})


def stamp_first(definition: str) -> bool:
    """Whether the first field of a ros2msg definition is a Header or a Time."""
    for raw in definition.splitlines():
        line = raw.split('#', 1)[0].strip()
        if not line:
            continue
        if '=' in line.split()[-1] or (len(line.split()) > 1 and '=' in line):
            continue  # a constant
        return line.split()[0] in _STAMP_TYPES
    return False


def cdr_stamp_ns(data: bytes) -> int:
    """The leading Time (sec, nanosec) of a CDR message in ns; 0 if the buffer is too short."""
    if len(data) < 12:
        return 0
    fmt = '<iI' if data[1] & 1 else '>iI'
    sec, nsec = struct.unpack_from(fmt, data, 4)
    return sec * 1_000_000_000 + nsec


def compile_regex(text: str, what: str) -> re.Pattern | None:
    """Compiled pattern or None for ''; ConfigError naming the option for a bad one."""
    if not text:
        return None
    try:
        return re.compile(text)
    except re.error as err:
        raise ConfigError(f'{what} {text!r} is not a valid regular expression ({err})') from None


@dataclass(frozen=True)
class TopicFilter:
    """Select topics: include regex (empty = all) minus exclude regex (``re.search``)."""

    include: str = ''
    exclude: str = ''

    def __post_init__(self) -> None:
        compile_regex(self.include, 'include regex')
        compile_regex(self.exclude, 'exclude regex')

    def matches(self, name: str) -> bool:
        inc = compile_regex(self.include, 'include regex')
        exc = compile_regex(self.exclude, 'exclude regex')
        return (inc is None or inc.search(name) is not None) and \
            (exc is None or exc.search(name) is None)


def is_hidden(name: str) -> bool:
    """ROS hidden topics (a name component starting with '_') are never recorded."""
    return any(part.startswith('_') for part in name.split('/'))


def request_qos(offers: list[QosProfile], depth: int = 1000) -> QosProfile:
    """The subscription QoS compatible with every offer (see module docstring)."""
    depth = max(int(depth), MIN_DEPTH)
    reliable = bool(offers) and all(o.reliability == 'reliable' for o in offers)
    latched = bool(offers) and all(o.durability == 'transient_local' for o in offers)
    return QosProfile(history='keep_last', depth=depth,
                      reliability='reliable' if reliable else 'best_effort',
                      durability='transient_local' if latched else 'volatile')


@dataclass
class TopicStats:
    """Live figures of one topic (see the module docstring for the loss estimate)."""

    count: int = 0
    gaps: int = 0
    lost: int = 0
    bytes: int = 0
    last_stamp: int | None = None
    steps: deque = field(default_factory=lambda: deque(maxlen=32))

    def period_ns(self) -> int | None:
        """Median stamp step when the stream is periodic, else None."""
        if len(self.steps) < 16:
            return None
        ordered = sorted(self.steps)
        med = ordered[len(ordered) // 2]
        regular = sum(1 for d in ordered if abs(d - med) <= 0.1 * med)
        return med if regular >= 0.9 * len(ordered) else None

    def observe_stamp(self, stamp: int) -> None:
        """Account one message stamped `stamp` ns (repeats and reorders are ignored)."""
        if stamp <= 0:
            return
        if self.last_stamp is not None and stamp > self.last_stamp:
            step = stamp - self.last_stamp
            period = self.period_ns()
            if period and step > 1.5 * period:
                self.gaps += int(round(step / period)) - 1
            else:
                self.steps.append(step)
        if self.last_stamp is None or stamp > self.last_stamp:
            self.last_stamp = stamp


@dataclass
class RecordSession:
    """A bag being recorded: writer + per-topic stats. Times are int64 ns."""

    path: Path
    topic_filter: TopicFilter = field(default_factory=TopicFilter)
    max_bytes: int = 0
    max_duration_ns: int = 0

    def __post_init__(self) -> None:
        self.writer = BagWriter(self.path, max_bytes=self.max_bytes,
                                max_duration_ns=self.max_duration_ns)
        self.stats: dict[str, TopicStats] = {}
        self.stamped: dict[str, bool] = {}

    def wants(self, name: str) -> bool:
        """A topic not recorded yet, not hidden, selected by the filter."""
        return name not in self.stats and not is_hidden(name) and \
            self.topic_filter.matches(name)

    def add_topic(self, info: TopicInfo, definition: str | None = None) -> None:
        """Add a topic; MessageDefinitionError when its definition is not installed."""
        text = definition if definition is not None else message_definition(info.type)
        self.writer.add_topic(info, text)
        self.stats.setdefault(info.name, TopicStats())
        self.stamped[info.name] = stamp_first(text)

    def record(self, topic: str, data: bytes, log_time: int) -> None:
        """Store one message received at `log_time` ns (publish_time: see module doc)."""
        st = self.stats[topic]
        stamp = cdr_stamp_ns(data) if self.stamped[topic] else 0
        st.observe_stamp(stamp)
        st.count += 1
        st.bytes += len(data)
        self.writer.write(topic, data, log_time, stamp if stamp > 0 else log_time, st.count)

    def message_lost(self, topic: str, n: int) -> None:
        self.stats[topic].lost += int(n)

    @property
    def recorded(self) -> int:
        return sum(s.count for s in self.stats.values())

    @property
    def lost(self) -> int:
        return sum(s.lost for s in self.stats.values())

    @property
    def gaps(self) -> int:
        return sum(s.gaps for s in self.stats.values())

    def close(self) -> None:
        self.writer.close()
