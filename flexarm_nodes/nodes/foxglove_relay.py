"""foxglove_relay node: the graph's topics, serialized and untouched, to the Foxglove app.

Thin wrapper around :class:`flexarm_nodes.view.relay.FoxgloveRelay` (a Foxglove WebSocket
server, ``ws://127.0.0.1:8765`` by default; docs/foxglove.md):
- advertises one channel per selected topic (ros2msg schema, CDR messages): the wire
  contract's topics (flexarm_msgs_py.topics, in the node's namespace) at start, before any
  client connects, and every other topic as soon as it appears in the graph (discovery every
  ``discovery_period`` wall seconds). (foxglove-sdk 0.30.3 can advertise a channel created
  while a client is connected before it accepts subscriptions to it: a client that subscribes
  at once gets "Unknown channel ID" and must subscribe again, e.g. by reconnecting. Channels
  that exist before the client connects are not affected.);
- subscribes in ROS (raw, QoS compatible with every publisher's offer, as the recorder does)
  only while a Foxglove client is subscribed to the channel, and unsubscribes when the last
  one leaves: with no client connected the relay takes nothing from the graph; a latched
  topic (transient local: robot_description, /tf_static) is delivered when a client
  subscribes;
- log time = receive time on the node clock (sim time under ``use_sim_time``); messages are
  handed to the server every ``flush_period`` (one wake-up of its threads per batch, not
  per message: see flexarm_nodes/view/relay.py);
- publishes relayed counts on ``status`` every ``status_period``;
- on SIGINT/SIGTERM the server is stopped.
"""
from __future__ import annotations

import sys
from dataclasses import dataclass, field

from flexarm_msgs_py.topics import TOPICS
from flexarm_msgs_py.values import Level
from flexarm_nodes.bag.errors import BagError
from flexarm_nodes.bag.recording import TopicFilter
from flexarm_nodes.nodes.bag_qos import from_rclpy, message_class, to_rclpy
from flexarm_nodes.nodes.base import FlexarmNode, StatusSettings
from flexarm_nodes.parameters import param
from flexarm_nodes.runtime.node_main import run_node
from flexarm_nodes.view.relay import (
    DEFAULT_HOST,
    DEFAULT_PORT,
    MAX_PORT,
    FoxgloveRelay,
    exposure_warning,
    view_qos,
)

QUEUE_DEPTH = 100


def lower_priority(increment: int) -> None:
    """Add `increment` to the nice value of every thread of the process (capped at 19), as
    `nice -n` does for a command (Linux: nice is per thread; threads created later inherit
    their creator's). Raising it needs no privilege; a thread that ended meanwhile is
    skipped."""
    import os

    from flexarm_nodes.runtime.realtime import thread_ids

    if increment <= 0:
        return
    for tid in thread_ids():
        try:
            os.setpriority(os.PRIO_PROCESS, tid,
                           min(19, os.getpriority(os.PRIO_PROCESS, tid) + increment))
        except OSError:
            continue


@dataclass(frozen=True)
class FoxgloveRelaySettings(StatusSettings):
    """The relay's parameters."""

    host: str = field(default=DEFAULT_HOST, metadata=param(
        'address the Foxglove WebSocket server listens on (127.0.0.1 = this machine only; '
        'any other address is reachable without authentication)', read_only=True))
    port: int = field(default=DEFAULT_PORT, metadata=param(
        'TCP port of the Foxglove WebSocket server (0 = any free port, logged)', '', low=0,
        high=MAX_PORT, read_only=True))
    include_regex: str = field(default='', metadata=param(
        'relay only topics matching this regex (re.search); empty = all', read_only=True))
    exclude_regex: str = field(default='', metadata=param(
        'never relay topics matching this regex', read_only=True))
    discovery_period: float = field(default=0.2, metadata=param(
        'topic discovery and client-demand period (wall clock)', 's', low=0.01, high=10.0,
        read_only=True))
    flush_period: float = field(default=0.02, metadata=param(
        'hand the received messages to the Foxglove server in batches this often (wall '
        'clock; the view lags by up to this much, the relay costs several times less CPU '
        'per message); 0 = each message at once', 's', low=0.0, high=1.0, read_only=True))
    reliable: bool = field(default=False, metadata=param(
        'subscribe with the publishers\' reliability, as the recorder does (every sample, '
        'resent to the relay when lost); false = best effort for volatile topics (a relay '
        'that falls behind drops samples and costs the publishers no resends); latched '
        '(transient local) topics are always reliable', read_only=True))
    niceness: int = field(default=10, metadata=param(
        'added to the nice value of every thread of the process, as nice -n (the view '
        'yields the CPU to the control loop; 0 = leave the scheduling alone)', '', low=0,
        high=19, read_only=True))


class FoxgloveRelayNode(FlexarmNode):
    """The foxglove_relay node (see module docstring)."""

    node_settings = FoxgloveRelaySettings

    def __init__(self, parameter_overrides=None, **node_kwargs) -> None:
        super().__init__('foxglove_relay', parameter_overrides, **node_kwargs)
        from rclpy.clock import Clock, ClockType

        p = self.settings
        if warning := exposure_warning(p.host):
            self.get_logger().warning(warning)
        contract = {self.resolve_topic_name(spec.name): spec.type for spec in TOPICS.values()}
        self.relay = FoxgloveRelay(p.host, p.port, TopicFilter(p.include_regex,
                                                               p.exclude_regex),
                                   name=self.get_fully_qualified_name(),
                                   known_topics=contract)
        for name, reason in self.relay.unavailable.items():
            self.get_logger().info(f'{name}: {reason}; advertised when it appears')
        lower_priority(p.niceness)  # after rclpy and the server started their threads
        self._subs: dict[str, object] = {}
        self._skipped: set[str] = set()
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(p.discovery_period, self._tick, clock=steady)
        self._flush_timer = None
        if p.flush_period > 0:   # runs only while something is subscribed (_follow_demand)
            self._flush_timer = self.create_timer(p.flush_period, self.relay.flush,
                                                  clock=steady)
            self._flush_timer.cancel()
        self.get_logger().info(f'Foxglove WebSocket server on {self.relay.url}')
        self._tick()

    # -- discovery and demand ---------------------------------------------------------------
    def _tick(self) -> None:
        self._discover()
        self._follow_demand()

    def _discover(self) -> None:
        for name, types in self.get_topic_names_and_types():
            if name in self._skipped or not self.relay.wants(name):
                continue
            if len(types) != 1:
                self.get_logger().warning(f'{name}: several types {types}; not relayed')
                self._skipped.add(name)
                continue
            try:
                message_class(types[0])
                self.relay.add_topic(name, types[0])
            except (AttributeError, ModuleNotFoundError, ValueError, BagError) as err:
                self.get_logger().warning(f'{name}: type {types[0]} not available ({err}); '
                                          'not relayed')
                self._skipped.add(name)

    def _follow_demand(self) -> None:
        demanded = self.relay.demanded()
        for name in sorted(demanded - set(self._subs)):
            infos = self.get_publishers_info_by_topic(name)
            if infos:  # else wait for a publisher, so the QoS can match its offer
                self._subscribe(name, infos)
        for name in sorted(set(self._subs) - demanded):
            self.destroy_subscription(self._subs.pop(name))
            self.get_logger().info(f'{name}: no Foxglove client; unsubscribed')
        if self._flush_timer is not None:
            if self._subs and self._flush_timer.is_canceled():
                self._flush_timer.reset()
            elif not self._subs and not self._flush_timer.is_canceled():
                self.relay.flush()
                self._flush_timer.cancel()

    def _subscribe(self, name: str, infos) -> None:
        qos = to_rclpy(view_qos([from_rclpy(i.qos_profile) for i in infos], QUEUE_DEPTH,
                                self.settings.reliable))
        relay, clock = self.relay, self.get_clock()
        send = relay.queue if self.settings.flush_period > 0 else relay.log

        def on_message(data, _name=name):
            send(_name, data, clock.now().nanoseconds)

        self._subs[name] = self.create_subscription(
            message_class(relay.types[name]), name, on_message, qos, raw=True)
        self.get_logger().info(f'relaying {name} [{relay.types[name]}] '
                               f'{qos.reliability.name.lower()}/{qos.durability.name.lower()}')

    # -- status ----------------------------------------------------------------------------
    def periodic_status(self) -> None:
        if not self.context.ok():
            return
        from rclpy.impl.implementation_singleton import rclpy_implementation

        r = self.relay
        values = {'url': r.url, 'channels': str(len(r.channels)),
                  'subscribed': str(len(self._subs)), 'relayed': str(r.relayed),
                  'dropped': str(r.dropped)}
        for name in sorted(self._subs):
            values[f'{name}.count'] = str(r.stats[name].count)
        try:
            self.publish_status(self.get_clock().now().nanoseconds,
                                Level.WARN if r.dropped else Level.OK,
                                f'{len(r.channels)} channels on {r.url}, {len(self._subs)} '
                                f'watched, {r.relayed} messages relayed', values)
        except rclpy_implementation.RCLError:  # context invalidated after the check
            pass

    def close(self) -> None:
        """Stop the server (called by run_node on shutdown)."""
        self.relay.close()
        print(f'foxglove_relay: {self.relay.url}: relayed={self.relay.relayed} '
              f'dropped={self.relay.dropped}', file=sys.stderr, flush=True)


def main(argv: list[str] | None = None, parameter_overrides=None) -> int:
    return run_node(lambda: FoxgloveRelayNode(parameter_overrides), 'foxglove_relay', argv)


if __name__ == '__main__':
    sys.exit(main())
