"""The Foxglove WebSocket relay, ROS-free: one Foxglove channel per ROS topic.

The foxglove_relay node (nodes/foxglove_relay.py) discovers the graph's topics and hands each
one to :class:`FoxgloveRelay`, which opens a channel on the Foxglove SDK's WebSocket server
(``foxglove-sdk``; protocol subprotocol ``foxglove.sdk.v1``/``foxglove.websocket.v1``):

- schema name = the ROS type (``sensor_msgs/msg/JointState``), schema encoding ``ros2msg``,
  schema data = the full message definition as rosbag2 stores it in MCAP
  (flexarm_nodes.bag.msgdefs), message encoding ``cdr``: the Foxglove app decodes the
  serialized ROS message itself, as it does for a ROS 2 MCAP bag;
- messages are logged as the node received them (the CDR bytes untouched) with a log time
  the node chooses (its clock's receive time), either at once (:meth:`FoxgloveRelay.log`) or
  queued and handed to the server in batches (:meth:`FoxgloveRelay.queue`,
  :meth:`FoxgloveRelay.flush`): the SDK wakes its server threads once per logged message,
  which costs ≈ 115 µs of CPU per message arriving at 1 kHz on the development machine, and
  ≈ 20 µs when they are handed over every 20 ms (``bench/view_cpu.py --sdk``);
- demand: a channel "has sinks" only while a WebSocket client is subscribed to it;
  :meth:`FoxgloveRelay.demanded` names those topics, so the node subscribes in ROS only to
  what someone is watching and the relay costs the graph nothing while no one is.

Security: the server speaks plain, unauthenticated WebSocket; on a host other than loopback
anyone who can reach the port sees every topic (:func:`exposure_warning`).
"""
from __future__ import annotations

import dataclasses
import ipaddress
from dataclasses import dataclass, field

from flexarm_nodes.bag.interfaces import QosProfile
from flexarm_nodes.bag.msgdefs import message_definition
from flexarm_nodes.bag.recording import TopicFilter, is_hidden, request_qos
from flexarm_nodes.errors import ConfigError

DEFAULT_HOST = '127.0.0.1'
DEFAULT_PORT = 8765
MAX_PORT = 65535
SCHEMA_ENCODING = 'ros2msg'
MESSAGE_ENCODING = 'cdr'
MAX_PENDING = 10000       # queued messages between flushes; more are dropped (counted)


def is_loopback(host: str) -> bool:
    """Whether `host` ('localhost', 127.0.0.0/8, ::1) is reachable from this machine only."""
    if host.lower() in ('localhost', 'localhost.localdomain', 'ip6-localhost'):
        return True
    try:
        return ipaddress.ip_address(host.strip('[]')).is_loopback
    except ValueError:
        return False


def exposure_warning(host: str) -> str | None:
    """The warning for a server other machines can reach, None on loopback."""
    if is_loopback(host):
        return None
    return (f'--host {host}: the Foxglove server is reachable from other machines without '
            'authentication or encryption, and relays every selected topic; prefer the '
            'default 127.0.0.1 and an ssh -L tunnel (docs/foxglove.md)')


def check_endpoint(host: str, port: int) -> None:
    """ConfigError for an empty host or a port outside [0, 65535] (0 = any free port)."""
    if not host:
        raise ConfigError('--host: empty (the default 127.0.0.1 is this machine only)')
    if not 0 <= int(port) <= MAX_PORT:
        raise ConfigError(f'--port {port}: out of range [0, {MAX_PORT}] (0 = any free port)')


def view_qos(offers: list[QosProfile], depth: int, reliable: bool = False) -> QosProfile:
    """The relay's subscription QoS: the recorder's (compatible with every offer,
    recording.request_qos) when `reliable` or when the topic is latched (transient local,
    delivered to a late subscriber only over a reliable reader); else best effort (it matches
    any offer; a relay that falls behind drops samples and the publishers resend nothing)."""
    qos = request_qos(offers, depth)
    if reliable or qos.durability == 'transient_local':
        return qos
    return dataclasses.replace(qos, reliability='best_effort')


def ws_url(host: str, port: int) -> str:
    """ws://host:port (an IPv6 address in brackets)."""
    bare = host.strip('[]')
    return f'ws://[{bare}]:{port}' if ':' in bare else f'ws://{host}:{port}'


@dataclass
class ChannelStats:
    """Messages and bytes relayed on one channel."""

    count: int = 0
    bytes: int = 0


@dataclass
class FoxgloveRelay:
    """A running Foxglove WebSocket server and its channels (module docstring).

    Construction opens the channels of `known_topics` ({topic: type}, those the filter
    selects; a type whose definition is not installed is left out and named in
    `unavailable`), then starts the server, so a client never sees them advertised late
    (foxglove-sdk 0.30.3 may advertise a channel created while a client is connected before
    it accepts subscriptions to it); ConfigError (one line) when it cannot listen on
    host:port. Call :meth:`close` to stop it. Methods are called from one thread (the
    node's executor); the SDK's server runs in its own threads.
    """

    host: str = DEFAULT_HOST
    port: int = DEFAULT_PORT
    topic_filter: TopicFilter = field(default_factory=TopicFilter)
    name: str = 'flexarm'
    known_topics: dict[str, str] = field(default_factory=dict)

    def __post_init__(self) -> None:
        import foxglove

        from flexarm_nodes.bag.errors import MessageDefinitionError

        check_endpoint(self.host, self.port)
        self._context = foxglove.Context()
        self.channels: dict[str, object] = {}
        self.types: dict[str, str] = {}
        self.stats: dict[str, ChannelStats] = {}
        self.unavailable: dict[str, str] = {}
        self.pending: list[tuple[str, bytes, int]] = []
        self.dropped = 0
        self._closed = False
        for topic, type_name in self.known_topics.items():
            if self.wants(topic):
                try:
                    self.add_topic(topic, type_name)
                except MessageDefinitionError as err:
                    self.unavailable[topic] = str(err)
        try:
            self.server = foxglove.start_server(name=self.name, host=self.host,
                                                port=int(self.port), context=self._context)
        except (RuntimeError, OverflowError) as err:
            reason = str(err).removeprefix('FoxgloveError: ')
            raise ConfigError(f'cannot listen on {self.host}:{self.port} ({reason})') from None
        self.requested_port = self.port
        self.port = int(self.server.port)

    @property
    def url(self) -> str:
        return ws_url(self.host, self.port)

    def wants(self, topic: str) -> bool:
        """A topic without a channel yet, not hidden, selected by the filter."""
        return topic not in self.channels and not is_hidden(topic) and \
            self.topic_filter.matches(topic)

    def add_topic(self, topic: str, type_name: str, definition: str | None = None) -> None:
        """Open (advertise) the channel of `topic` of ROS type `type_name` ('pkg/msg/Type');
        the definition is read from the installed share folders unless given
        (MessageDefinitionError when it is not installed)."""
        from foxglove import Channel, Schema

        text = definition if definition is not None else message_definition(type_name)
        schema = Schema(name=type_name, encoding=SCHEMA_ENCODING, data=text.encode('utf-8'))
        self.channels[topic] = Channel(topic, schema=schema, message_encoding=MESSAGE_ENCODING,
                                       context=self._context)
        self.types[topic] = type_name
        self.stats[topic] = ChannelStats()

    def demanded(self) -> set[str]:
        """Topics at least one WebSocket client is subscribed to."""
        return {t for t, ch in self.channels.items() if ch.has_sinks()}

    def log(self, topic: str, data: bytes, log_time_ns: int) -> None:
        """Send one serialized message of `topic` to its subscribers, stamped `log_time_ns`."""
        st = self.stats[topic]
        st.count += 1
        st.bytes += len(data)
        self.channels[topic].log(bytes(data), log_time=int(log_time_ns))

    def queue(self, topic: str, data: bytes, log_time_ns: int) -> None:
        """Keep one message for the next :meth:`flush` (beyond MAX_PENDING it is dropped and
        counted in `dropped`)."""
        if len(self.pending) >= MAX_PENDING:
            self.dropped += 1
            return
        self.pending.append((topic, data, log_time_ns))

    def flush(self) -> int:
        """Log every queued message, in arrival order; returns how many."""
        batch, self.pending = self.pending, []
        for topic, data, log_time_ns in batch:
            self.log(topic, data, log_time_ns)
        return len(batch)

    @property
    def relayed(self) -> int:
        return sum(s.count for s in self.stats.values())

    def close(self) -> None:
        """Unadvertise every channel and stop the server (idempotent)."""
        if self._closed:
            return
        self._closed = True
        for ch in self.channels.values():
            ch.close()
        if hasattr(self, 'server'):
            self.server.stop()
