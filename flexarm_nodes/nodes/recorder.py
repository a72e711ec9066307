"""recorder node: every (selected) topic, serialized and untouched, into a rosbag2 MCAP bag.

Thin wrapper around :class:`flexarm_nodes.bag.recording.RecordSession`:
- discovers topics every ``discovery_period`` wall seconds (new ones are picked up while
  recording), subscribes raw with a QoS compatible with every publisher's offer, depth ≥ 100;
- log_time = receive time on the node clock (sim time under ``use_sim_time``), publish_time =
  the message's header stamp when its type starts with one (else log_time), sequence = the
  per-topic receive count;
- publishes per-topic counts, sample-lost events (``lost``) and stamp-grid gaps (``gaps``, see
  flexarm_nodes.bag.recording) on ``status`` every ``status_period``;
- on SIGINT/SIGTERM (rclpy shutdown) the bag is finalised and metadata.yaml written.
"""
from __future__ import annotations

import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

from flexarm_msgs_py.convert import NS_PER_S
from flexarm_msgs_py.values import Level
from flexarm_nodes.bag.errors import BagError
from flexarm_nodes.bag.interfaces import TopicInfo
from flexarm_nodes.bag.recording import RecordSession, TopicFilter
from flexarm_nodes.errors import ConfigError
from flexarm_nodes.nodes.bag_qos import from_rclpy, message_class, to_rclpy, type_hash_text
from flexarm_nodes.nodes.base import FlexarmNode, StatusSettings
from flexarm_nodes.parameters import param
from flexarm_nodes.runtime.node_main import run_node


@dataclass(frozen=True)
class RecorderSettings(StatusSettings):
    """The recorder's parameters."""

    out: str = field(default='', metadata=param(
        'bag directory to create (must not exist); empty = flexarm_<date>_<time> in the '
        'working directory', read_only=True))
    include_regex: str = field(default='', metadata=param(
        'record only topics matching this regex (re.search); empty = all', read_only=True))
    exclude_regex: str = field(default='', metadata=param(
        'never record topics matching this regex', read_only=True))
    max_bytes: int = field(default=0, metadata=param(
        'split to a new file at this size (0 = never)', 'B', low=0, read_only=True))
    max_duration: float = field(default=0.0, metadata=param(
        'split to a new file after this much log time (0 = never)', 's', low=0.0,
        read_only=True))
    depth: int = field(default=1000, metadata=param(
        'subscription queue depth (KEEP_LAST)', 'messages', low=100, high=100000,
        read_only=True))
    discovery_period: float = field(default=0.2, metadata=param(
        'topic discovery period (wall clock)', 's', low=0.01, high=10.0, read_only=True))


def default_bag_name() -> str:
    return time.strftime('flexarm_%Y_%m_%d-%H_%M_%S')


class Recorder(FlexarmNode):
    """The recorder node (see module docstring)."""

    node_settings = RecorderSettings

    def __init__(self, parameter_overrides=None, **node_kwargs) -> None:
        super().__init__('recorder', parameter_overrides, **node_kwargs)
        from rclpy.clock import Clock, ClockType

        p = self.settings
        out = Path(p.out or default_bag_name())
        try:
            self.session = RecordSession(out, TopicFilter(p.include_regex, p.exclude_regex),
                                         p.max_bytes, int(p.max_duration * NS_PER_S))
        except BagError as err:
            raise ConfigError(str(err)) from None
        self._depth = p.depth
        self._subs = {}
        self._skipped: set[str] = set()
        self.create_timer(p.discovery_period, self._discover,
                          clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.get_logger().info(f'recording to {out}')
        self._discover()

    # -- discovery -------------------------------------------------------------------------
    def _discover(self) -> None:
        for name, types in self.get_topic_names_and_types():
            if name in self._skipped:
                continue
            if name in self._subs:
                continue
            if not self.session.wants(name):
                continue
            if len(types) != 1:
                self.get_logger().warning(f'{name}: several types {types}; not recorded')
                self._skipped.add(name)
                continue
            infos = self.get_publishers_info_by_topic(name)
            if not infos:
                continue  # wait for a publisher, so the QoS can match its offer
            self._subscribe(name, types[0], infos)

    def _subscribe(self, name: str, type_name: str, infos) -> None:
        from rclpy.event_handler import SubscriptionEventCallbacks

        from flexarm_nodes.bag.recording import request_qos

        try:
            cls = message_class(type_name)
        except (AttributeError, ModuleNotFoundError, ValueError) as err:
            self.get_logger().warning(f'{name}: type {type_name} not importable ({err}); '
                                      'not recorded')
            self._skipped.add(name)
            return
        offers = tuple(from_rclpy(i.qos_profile) for i in infos)
        hashes = {type_hash_text(i.topic_type_hash) for i in infos} - {''}
        info = TopicInfo(name, type_name, 'cdr', offers, sorted(hashes)[0] if hashes else '')
        try:
            self.session.add_topic(info)
        except BagError as err:
            self.get_logger().warning(f'{name}: {err}; not recorded')
            self._skipped.add(name)
            return
        qos = to_rclpy(request_qos(list(offers), self._depth))
        session, clock = self.session, self.get_clock()

        def on_message(data, _name=name):
            if self.exit_code is not None:
                return
            try:
                session.record(_name, data, clock.now().nanoseconds)
            except OSError as err:  # disk full, directory removed: stop, keep what we have
                self.get_logger().error(f'cannot write {session.writer.current_file}: '
                                        f'{err.strerror or err}; stopping')
                self.request_exit(1)

        def on_lost(event, _name=name):
            session.message_lost(_name, event.total_count_change)

        self._subs[name] = self.create_subscription(
            cls, name, on_message, qos, raw=True,
            event_callbacks=SubscriptionEventCallbacks(message_lost=on_lost))
        self.get_logger().info(f'recording {name} [{type_name}] '
                               f'{qos.reliability.name.lower()}/{qos.durability.name.lower()}')

    # -- status ----------------------------------------------------------------------------
    def periodic_status(self) -> None:
        if not self.context.ok():  # shutting down (SIGINT/SIGTERM): the bag is being closed
            return
        from rclpy.impl.implementation_singleton import rclpy_implementation

        s = self.session
        values = {'recorded': str(s.recorded), 'lost': str(s.lost), 'gaps': str(s.gaps),
                  'topics': str(len(s.stats)), 'file': str(s.writer.current_file)}
        for name, st in sorted(s.stats.items()):
            values[f'{name}.count'] = str(st.count)
            values[f'{name}.lost'] = str(st.lost)
            values[f'{name}.gaps'] = str(st.gaps)
        level = Level.WARN if s.lost else Level.OK
        try:
            self.publish_status(self.get_clock().now().nanoseconds, level,
                                f'{s.recorded} messages on {len(s.stats)} topics, {s.lost} '
                                f'lost, {s.gaps} stamp gaps', values, str(s.path))
        except rclpy_implementation.RCLError:  # context invalidated after the check
            pass

    def close(self) -> None:
        """Finalise the bag (called by run_node on shutdown)."""
        try:
            self.session.close()
        except OSError as err:
            print(f'recorder: {self.session.path}: could not finalise ({err}); run `flexarm '
                  f'bag recover {self.session.path}`', file=sys.stderr, flush=True)
            return
        print(f'recorder: {self.session.path}: recorded={self.session.recorded} '
              f'lost={self.session.lost} gaps={self.session.gaps}', file=sys.stderr, flush=True)


def main(argv: list[str] | None = None, parameter_overrides=None) -> int:
    return run_node(lambda: Recorder(parameter_overrides), 'recorder', argv,
                    stop_deadline_s=30.0)


if __name__ == '__main__':
    sys.exit(main())
