"""recorder node: every (selected) topic, serialized and untouched, into a rosbag2 MCAP bag.

Thin wrapper around :class:`flexarm_nodes.bag.recording.RecordSession` (DESIGN §5):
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
from pathlib import Path

from rclpy.node import Node

from flexarm_msgs_py.convert import make_status
from flexarm_msgs_py.qos import topic_qos
from flexarm_msgs_py.topics import topic
from flexarm_msgs_py.values import Level, StatusEntry
from flexarm_nodes.bag.errors import BagError
from flexarm_nodes.bag.interfaces import TopicInfo
from flexarm_nodes.bag.recording import RecordSession, TopicFilter
from flexarm_nodes.errors import ConfigError
from flexarm_nodes.nodes.bag_qos import from_rclpy, message_class, to_rclpy, type_hash_text
from flexarm_nodes.nodes.params import ParamSpec, declare_all
from flexarm_nodes.runtime.node_main import run_node


def recorder_params() -> tuple[ParamSpec, ...]:
    return (
        ParamSpec('out', '', 'bag directory to create (must not exist); empty = '
                  'flexarm_<date>_<time> in the working directory', read_only=True),
        ParamSpec('include_regex', '', 'record only topics matching this regex (re.search); '
                  'empty = all', read_only=True),
        ParamSpec('exclude_regex', '', 'never record topics matching this regex',
                  read_only=True),
        ParamSpec('max_bytes', 0, 'split to a new file at this size (0 = never)', 'B', 0,
                  None, read_only=True),
        ParamSpec('max_duration', 0.0, 'split to a new file after this much log time '
                  '(0 = never)', 's', 0.0, None, read_only=True),
        ParamSpec('depth', 1000, 'subscription queue depth (KEEP_LAST)', '', 100, 100000,
                  read_only=True),
        ParamSpec('discovery_period', 0.2, 'topic discovery period (wall clock)', 's', 0.01,
                  10.0, read_only=True),
        ParamSpec('status_period', 0.5, 'status publishing period (wall clock)', 's', 0.05,
                  60.0, read_only=True),
    )


def default_bag_name() -> str:
    return time.strftime('flexarm_%Y_%m_%d-%H_%M_%S')


class Recorder(Node):
    """The recorder node (see module docstring)."""

    def __init__(self, parameter_overrides=None) -> None:
        super().__init__('recorder', parameter_overrides=parameter_overrides or [])
        from rclpy.clock import Clock, ClockType

        p = declare_all(self, recorder_params())
        out = Path(p['out'] or default_bag_name())
        try:
            self.session = RecordSession(out, TopicFilter(p['include_regex'],
                                                          p['exclude_regex']),
                                         p['max_bytes'], int(p['max_duration'] * 1e9))
        except BagError as err:
            raise ConfigError(str(err)) from None
        self.exit_code = None
        self._depth = p['depth']
        self._subs = {}
        self._skipped: set[str] = set()
        self._status_pub = self.create_publisher(
            topic('status').msg_class(), topic('status').name, topic_qos('status'))
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(p['discovery_period'], self._discover, clock=steady)
        self.create_timer(p['status_period'], self._publish_status, clock=steady)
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
                self.get_logger().warn(f'{name}: several types {types}; not recorded')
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
            self.get_logger().warn(f'{name}: type {type_name} not importable ({err}); '
                                   'not recorded')
            self._skipped.add(name)
            return
        offers = tuple(from_rclpy(i.qos_profile) for i in infos)
        hashes = {type_hash_text(i.topic_type_hash) for i in infos} - {''}
        info = TopicInfo(name, type_name, 'cdr', offers, sorted(hashes)[0] if hashes else '')
        try:
            self.session.add_topic(info)
        except BagError as err:
            self.get_logger().warn(f'{name}: {err}; not recorded')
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
                self.exit_code = 1

        def on_lost(event, _name=name):
            session.message_lost(_name, event.total_count_change)

        self._subs[name] = self.create_subscription(
            cls, name, on_message, qos, raw=True,
            event_callbacks=SubscriptionEventCallbacks(message_lost=on_lost))
        self.get_logger().info(f'recording {name} [{type_name}] '
                               f'{qos.reliability.name.lower()}/{qos.durability.name.lower()}')

    # -- status ----------------------------------------------------------------------------
    def status_entry(self) -> StatusEntry:
        s = self.session
        values = {'recorded': str(s.recorded), 'lost': str(s.lost), 'gaps': str(s.gaps),
                  'topics': str(len(s.stats)), 'file': str(s.writer.current_file)}
        for name, st in sorted(s.stats.items()):
            values[f'{name}.count'] = str(st.count)
            values[f'{name}.lost'] = str(st.lost)
            values[f'{name}.gaps'] = str(st.gaps)
        level = Level.WARN if s.lost else Level.OK
        return StatusEntry('recorder', level,
                           f'{s.recorded} messages on {len(s.stats)} topics, {s.lost} lost, '
                           f'{s.gaps} stamp gaps', str(s.path), values)

    def _publish_status(self) -> None:
        if not self.context.ok():  # shutting down (SIGINT/SIGTERM): the bag is being closed
            return
        from rclpy.impl.implementation_singleton import rclpy_implementation

        try:
            self._status_pub.publish(make_status(self.get_clock().now().nanoseconds,
                                                 [self.status_entry()]))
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
