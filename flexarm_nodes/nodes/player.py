"""player node: republish a bag's serialized messages with the recorded timing.

Thin wrapper around :class:`flexarm_nodes.bag.playback.Playback`. A playback thread sleeps
until each message is due (wall clock, steady) and publishes the CDR bytes untouched
(``publish(bytes)``) on a publisher with the recorded QoS offer; with ``clock`` it first
publishes /clock = the message's log time (plus loop laps), so nodes under use_sim_time re-run
on the recorded time line. Pause/resume: the runtime parameter ``paused``
(``ros2 param set /flexarm/player paused true``). Remaps 'FROM:=TO' (comma-separated) rename
topics, so a node re-run on recorded data can publish beside the recorded output.
"""
from __future__ import annotations

import sys
import threading
import time
from dataclasses import dataclass, field

from flexarm_msgs_py.convert import NS_PER_S, make_clock
from flexarm_msgs_py.topics import topic
from flexarm_nodes.bag.errors import BagError
from flexarm_nodes.bag.playback import (
    Playback,
    parse_remaps,
    prefetch,
    remap_name,
    select_topics,
)
from flexarm_nodes.bag.reader import BagReader
from flexarm_nodes.errors import ConfigError
from flexarm_nodes.nodes.bag_qos import message_class, offer_for_playback
from flexarm_nodes.nodes.base import FlexarmNode, NodeSettings
from flexarm_nodes.parameters import param
from flexarm_nodes.runtime.node_main import run_node

BUSY_WAIT_NS = 1_000_000  # the last 1 ms before a message: short sleeps, then a spin
SWITCH_INTERVAL_S = 2e-4  # GIL hand-over between the playback and executor threads


def _required(value) -> str | None:
    return None if value else 'a bag directory is required'


@dataclass(frozen=True)
class PlayerSettings(NodeSettings):
    """The player's parameters."""

    bag: str = field(default='', metadata=param(
        'bag directory to play', read_only=True, check=_required))
    rate: float = field(default=1.0, metadata=param(
        'playback speed factor', '', low=1e-3, high=1e3, read_only=True))
    loop: bool = field(default=False, metadata=param(
        'restart after the last message', read_only=True))
    start_offset: float = field(default=0.0, metadata=param(
        'skip this much of the bag from its start', 's', low=0.0, read_only=True))
    include_regex: str = field(default='', metadata=param(
        'play only topics matching (re.search)', read_only=True))
    exclude_regex: str = field(default='', metadata=param(
        'do not play topics matching', read_only=True))
    remaps: str = field(default='', metadata=param(
        "comma-separated 'FROM:=TO' topic renames", read_only=True))
    clock: bool = field(default=False, metadata=param(
        'publish /clock with the recorded log times', read_only=True))
    paused: bool = field(default=False, metadata=param(
        'pause (true) / resume (false) playback'))
    wait_for_subscribers: float = field(default=0.0, metadata=param(
        'before starting, wait up to this long until every played topic has a subscriber '
        '(0 = start at once)', 's', low=0.0, high=600.0, read_only=True))
    exit_when_done: bool = field(default=True, metadata=param(
        'exit when the bag has been played', read_only=True))


class Player(FlexarmNode):
    """The player node (see module docstring)."""

    node_settings = PlayerSettings
    publishes_status = False

    def __init__(self, parameter_overrides=None, **node_kwargs) -> None:
        super().__init__('player', parameter_overrides, **node_kwargs)
        p = self.settings
        remaps = parse_remaps([r for r in p.remaps.split(',') if r.strip()])
        try:
            reader = BagReader(p.bag)
            names = select_topics([t.name for t in reader.topics], p.include_regex,
                                  p.exclude_regex)
            if p.clock:
                names = [n for n in names if n != topic('clock').name]
        except BagError as err:
            raise ConfigError(str(err)) from None
        self._pubs = {}
        for info in reader.topics:
            if info.name not in names:
                continue
            try:
                cls = message_class(info.type)
            except (ImportError, AttributeError, ValueError):
                self.get_logger().warning(f'{info.name}: type {info.type} not installed; '
                                          'skipped')
                continue
            self._pubs[info.name] = self.create_publisher(
                cls, remap_name(info.name, remaps), offer_for_playback(info.offered_qos))
        played = list(self._pubs)
        try:
            self.playback = Playback(lambda: prefetch(reader.messages(played)), p.rate,
                                     int(p.start_offset * NS_PER_S), p.loop)
        except BagError as err:
            raise ConfigError(str(err)) from None
        n_msgs = sum(reader.metadata.counts.get(n, 0) for n in played)
        self._clock_pub = self.publisher('clock') if p.clock else None
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self.published = 0
        sys.setswitchinterval(SWITCH_INTERVAL_S)
        self._thread = threading.Thread(target=self._run, name='playback', daemon=True)
        self._thread.start()
        self.get_logger().info(f'playing {p.bag}: {n_msgs} messages on '
                               f'{len(self._pubs)} topics at rate {p.rate}')

    def apply_settings(self, new, changed) -> None:
        if 'paused' in changed:
            paused = new[PlayerSettings].paused
            with self._lock:
                now = time.monotonic_ns()
                (self.playback.pause if paused else self.playback.resume)(now)

    def _wait_for_subscribers(self) -> None:
        deadline = time.monotonic() + self.settings.wait_for_subscribers
        while time.monotonic() < deadline and not self._stop.is_set():
            if all(pub.get_subscription_count() > 0 for pub in self._pubs.values()):
                return
            self._stop.wait(0.01)

    def _run(self) -> None:
        if self.settings.wait_for_subscribers > 0:
            self._wait_for_subscribers()
        last_clock = -1
        with self._lock:
            self.playback.start(time.monotonic_ns())
            if self.settings.paused:
                self.playback.pause(time.monotonic_ns())
        while not self._stop.is_set():
            with self._lock:
                try:
                    batch = self.playback.pop_due(time.monotonic_ns())
                except BagError as err:
                    self.get_logger().error(f'stopping: {err}')
                    self.request_exit(1)
                    return
                finished = self.playback.finished
                due = self.playback.due_wall_ns()
            for msg, bag_time in batch:
                if self._clock_pub is not None and bag_time > last_clock:
                    self._clock_pub.publish(make_clock(bag_time))
                    last_clock = bag_time
                self._pubs[msg.topic].publish(msg.data)
                self.published += 1
            if finished:
                break
            if due is None or self.playback.paused:
                self._stop.wait(0.01)
                continue
            wait = due - time.monotonic_ns()
            if wait > BUSY_WAIT_NS:
                time.sleep((wait - BUSY_WAIT_NS) / 1e9)
            elif wait > 200_000:
                time.sleep(100e-6)
            else:
                while time.monotonic_ns() < due:
                    pass
        self.get_logger().info(f'played {self.published} messages')
        if self.settings.exit_when_done:
            self.request_exit(0)

    def close(self) -> None:
        self._stop.set()
        self._thread.join(timeout=2.0)


def main(argv: list[str] | None = None, parameter_overrides=None) -> int:
    return run_node(lambda: Player(parameter_overrides), 'player', argv)


if __name__ == '__main__':
    sys.exit(main())
