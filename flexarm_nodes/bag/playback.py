"""Playback schedule, ROS-free: when each recorded message is due on the wall clock.

A message logged at t (ns) is due at  wall_0 + (t − t_0 − offset)/rate  where t_0 is the bag's
first log time, offset the start offset (messages before t_0 + offset are skipped) and wall_0
the wall time playback (re)started; pausing shifts wall_0 by the paused span, so relative
timing is kept. With loop, the sequence restarts after the last message (one period =
t_last − t_0 − offset + one mean message step). Messages are streamed from the bag, never all
held in memory.
"""
from __future__ import annotations

import queue
import threading
from collections.abc import Callable, Iterable, Iterator, Sequence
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
    """The wall-clock schedule of a message stream, read lazily (bags of any length).

    source: returns a fresh iterator over the messages in log-time order (called once per
    loop lap). Only the next message is held in memory.
    """

    source: Callable[[], Iterable[BagMessage]]
    rate: float = 1.0
    start_offset_ns: int = 0
    loop: bool = False

    def __post_init__(self) -> None:
        if not (self.rate > 0.0 and self.rate < float('inf')):
            raise ConfigError(f'rate {self.rate!r}: must be > 0 and finite')
        if self.start_offset_ns < 0:
            raise ConfigError(f'start offset {self.start_offset_ns / 1e9} s: must be >= 0')
        self.lap = 0
        self.period_ns = 0
        self.wall0: int | None = None
        self.paused_at: int | None = None
        self.t_begin = 0
        self._it = iter(self.source())
        first = next(self._it, None)
        self.t_begin = (first.log_time if first else 0) + self.start_offset_ns
        self._next = first
        while self._next is not None and self._next.log_time < self.t_begin:
            self._next = next(self._it, None)
        self._n_lap = 0  # messages of the first lap (for the loop period)
        self._first_t = self._next.log_time if self._next else None
        self._last_t = self._first_t

    def _advance(self) -> None:
        self._next = next(self._it, None)
        if self._next is not None or not self.loop:
            return
        if self.lap == 0:  # the first lap is complete: one period = span + one mean step
            n, span = self._n_lap, self._last_t - self.t_begin
            step = (self._last_t - self._first_t) // (n - 1) if n > 1 else 0
            self.period_ns = span + step
        self.lap += 1
        self._it = iter(self.source())
        self._next = next(self._it, None)
        while self._next is not None and self._next.log_time < self.t_begin:
            self._next = next(self._it, None)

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
        return self._next is None or (self.loop and self.lap > 0 and self.period_ns <= 0)

    def bag_time(self) -> int:
        """Log time (+ loop laps) of the next message."""
        return self._next.log_time + self.lap * self.period_ns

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
            out.append((self._next, self.bag_time()))
            if self.lap == 0:
                self._n_lap += 1
                self._last_t = self._next.log_time
            self._advance()


_END = object()


def prefetch(items: Iterable, maxsize: int = 20000) -> Iterator:
    """Iterate `items` in a background thread, `maxsize` ahead of the consumer.

    Chunk reads and decompression then happen off the timing-critical thread. An exception
    raised by `items` is re-raised in the consumer.
    """
    q: queue.Queue = queue.Queue(maxsize=maxsize)

    def fill() -> None:
        try:
            for item in items:
                q.put(item)
        except BaseException as err:  # noqa: BLE001 - handed to the consumer
            q.put(_Failure(err))
        q.put(_END)

    threading.Thread(target=fill, name='bag-prefetch', daemon=True).start()
    while True:
        item = q.get()
        if item is _END:
            return
        if isinstance(item, _Failure):
            raise item.error
        yield item


@dataclass(frozen=True)
class _Failure:
    error: BaseException


def select_topics(names: Sequence[str], include: str, exclude: str) -> list[str]:
    """Topic names kept by include/exclude regexes (re.search; empty include = all)."""
    from flexarm_nodes.bag.recording import TopicFilter

    f = TopicFilter(include, exclude)
    return [n for n in names if f.matches(n)]


__all__ = ['Playback', 'parse_remaps', 'prefetch', 'remap_name', 'select_topics']
