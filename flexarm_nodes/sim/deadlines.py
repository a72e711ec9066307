"""Command deadlines seen from the plant: did the answer to sample k come within one period?

In `realtime` a controller answers sample k with a command stamped t_k. The plant notes the
wall time each sample went out and each answer came in; an answer later than one sensor
period after its sample, or none at all (the sample falls out of the last `horizon` samples
unanswered), is a late cycle: the arm's next step had to run on the previous command. This
is the probe-free view of the cascade's timing (no observer's own scheduling in it).
Counted per command stream from its first answer on, for samples stamped at or after
`count_from_ns` (the plant starts counting after a warm-up: the first cycles of a freshly
started graph, while DDS matches and Python warms up, are start-up, not timing); reported
on the plant's `status` as `<stream>_cycles`, `<stream>_late` and `<stream>_late_pct`.
"""
from __future__ import annotations

from collections import OrderedDict


class CommandDeadlines:
    """Late answers per command stream (module docstring). Times are wall seconds given by
    the caller; stamps are the samples' header stamps [ns]."""

    def __init__(self, streams: tuple[str, ...], period: float, horizon: int = 50,
                 count_from_ns: int = 0) -> None:
        self.streams = tuple(streams)
        self.count_from_ns = int(count_from_ns)
        self.period = float(period)
        self.horizon = int(horizon)
        self.cycles = dict.fromkeys(self.streams, 0)
        self.late = dict.fromkeys(self.streams, 0)
        self._pending: dict[str, OrderedDict[int, float]] = {}

    def published(self, stamp_ns: int, wall: float) -> None:
        """Sample `stamp_ns` went out at `wall`."""
        if stamp_ns < self.count_from_ns:
            return
        for stream, pending in self._pending.items():
            pending[stamp_ns] = wall
            while len(pending) > self.horizon:      # never answered: late
                pending.popitem(last=False)
                self.cycles[stream] += 1
                self.late[stream] += 1

    def answered(self, stream: str, stamp_ns: int, wall: float) -> bool:
        """A command of `stream` answering sample `stamp_ns` arrived at `wall`; True if late.
        Answers to unknown samples (before the stream's first answer, resends) count nothing.
        """
        pending = self._pending.get(stream)
        if pending is None:
            self._pending[stream] = OrderedDict()
            return False
        sent = pending.pop(stamp_ns, None)
        if sent is None:
            return False
        # every older sample still pending was skipped by the controller: late
        while pending and next(iter(pending)) < stamp_ns:
            pending.popitem(last=False)
            self.cycles[stream] += 1
            self.late[stream] += 1
        self.cycles[stream] += 1
        late = wall - sent > self.period
        if late:
            self.late[stream] += 1
        return late

    def values(self) -> dict[str, str]:
        out = {}
        for s in self.streams:
            n, k = self.cycles[s], self.late[s]
            out[f'{s}_cycles'] = str(n)
            out[f'{s}_late'] = str(k)
            out[f'{s}_late_pct'] = f'{100.0 * k / n:.3f}' if n else 'nan'
        return out
