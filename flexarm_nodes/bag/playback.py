"""Playback schedule, ROS-free: when each recorded message is due on the wall clock.

A message logged at t (ns) is due at  wall_0 + (t − t_0 − offset)/rate  where t_0 is the bag's
first log time, offset the start offset (messages before t_0 + offset are skipped) and wall_0
the wall time playback (re)started; pausing shifts wall_0 by the paused span, so relative
timing is kept. With loop, the sequence restarts after the last message (one period =
t_last − t_0 − offset + one median message step).
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from flexarm_nodes.bag.interfaces import BagMessage
from flexarm_nodes.errors import ConfigError


def parse_remaps(items: Sequence[str]) -> dict[str, str]:
    """{'from': 'to'} from 'from:=to' strings; ConfigError for a malformed one."""
    out = {}
    for item in items:
        a, sep, b = item.partition(':=')
        if not sep or not a or not b:
            raise ConfigError(f'--remap {item!r}: expected FROM:=TO')
        out[a] = b
    return out


def remap_name(name: str, remaps: dict[str, str]) -> str:
    """The remapped topic name: exact match, or a relative FROM matching the name's tail."""
    if name in remaps:
        return remaps[name]
    for a, b in remaps.items():
        if not a.startswith('/') and name.endswith('/' + a):
            prefix = name[: -len(a)]
            return b if b.startswith('/') else prefix + b
    return name


@dataclass
class Playback:
    """The wall-clock schedule of a list of messages (sorted by log_time)."""

    messages: Sequence[BagMessage]
    rate: float = 1.0
    start_offset_ns: int = 0
    loop: bool = False

    def __post_init__(self) -> None:
        if not (self.rate > 0.0 and self.rate < float('inf')):
            raise ConfigError(f'rate {self.rate!r}: must be > 0 and finite')
        if self.start_offset_ns < 0:
            raise ConfigError(f'start offset {self.start_offset_ns / 1e9} s: must be >= 0')
        t0 = self.messages[0].log_time if self.messages else 0
        self.t_begin = t0 + self.start_offset_ns
        self.items = [m for m in self.messages if m.log_time >= self.t_begin]
        steps = sorted(b.log_time - a.log_time for a, b in zip(self.items, self.items[1:]))
        step = steps[len(steps) // 2] if steps else 0
        self.period_ns = (self.items[-1].log_time - self.t_begin + step) if self.items else 0
        self.index = 0
        self.lap = 0
        self.wall0: int | None = None
        self.paused_at: int | None = None

    def start(self, wall_ns: int) -> None:
        self.wall0 = int(wall_ns)

    def pause(self, wall_ns: int) -> None:
        if self.paused_at is None:
            self.paused_at = int(wall_ns)

    def resume(self, wall_ns: int) -> None:
        if self.paused_at is not None and self.wall0 is not None:
            self.wall0 += int(wall_ns) - self.paused_at
        self.paused_at = None

    @property
    def paused(self) -> bool:
        return self.paused_at is not None

    @property
    def finished(self) -> bool:
        return not self.items or (not self.loop and self.index >= len(self.items))

    def bag_time(self, i: int | None = None) -> int:
        """Log time (+ loop laps) of message i (default: the next one)."""
        i = self.index if i is None else i
        return self.items[i].log_time + self.lap * self.period_ns

    def due_wall_ns(self) -> int | None:
        """Wall time the next message is due; None when finished or not started."""
        if self.finished or self.wall0 is None:
            return None
        return self.wall0 + int((self.bag_time() - self.t_begin) / self.rate)

    def pop_due(self, wall_ns: int) -> list[tuple[BagMessage, int]]:
        """Messages due at `wall_ns` as (message, bag time incl. laps); advances."""
        out = []
        if self.paused:
            return out
        while True:
            due = self.due_wall_ns()
            if due is None or due > wall_ns:
                return out
            out.append((self.items[self.index], self.bag_time()))
            self.index += 1
            if self.loop and self.index >= len(self.items):
                self.index, self.lap = 0, self.lap + 1


def select_topics(names: Sequence[str], include: str, exclude: str) -> list[str]:
    """Topic names kept by include/exclude regexes (re.search; empty include = all)."""
    from flexarm_nodes.bag.recording import TopicFilter

    f = TopicFilter(include, exclude)
    return [n for n in names if f.matches(n)]


__all__ = ['Playback', 'parse_remaps', 'remap_name', 'select_topics']
