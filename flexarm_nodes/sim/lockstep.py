"""Lockstep bookkeeping: which inputs stamped t_k have arrived (docs/architecture.md, Timing and
lockstep protocol).

plant_sim publishes the sensor set of sample k (stamp t_k) and may advance to t_{k+1} only
when every topic in `inputs` has delivered a message stamped exactly t_k. While it waits
longer than `resend` wall seconds it republishes the t_k sensor set (late joiners); after
`timeout` wall seconds (0 = wait forever) it proceeds with the held inputs (zero-order hold)
and counts a miss. Wall times are arguments: nothing here reads a clock.
"""
from __future__ import annotations

import enum
from collections.abc import Sequence


class Action(enum.Enum):
    """What the node should do while waiting."""

    WAIT = 'wait'
    STEP = 'step'
    RESEND = 'resend'
    TIMEOUT = 'timeout'


class LockstepGate:
    """Arrival sets per stamp for a fixed list of input topics."""

    def __init__(self, inputs: Sequence[str], resend: float, timeout: float) -> None:
        self.inputs = tuple(dict.fromkeys(inputs))
        self.resend = float(resend)
        self.timeout = float(timeout)
        self.stamp_ns: int | None = None
        self._arrived: dict[int, set[str]] = {}
        self._since = 0.0
        self._last_send = 0.0
        self.misses = 0
        self.resends = 0
        self.late = 0  # messages stamped before the stamp being waited for

    def begin(self, stamp_ns: int, now: float) -> None:
        """Start waiting for the inputs stamped `stamp_ns` (sensor set just published at wall
        time `now`)."""
        self.stamp_ns = int(stamp_ns)
        self._arrived = {s: a for s, a in self._arrived.items() if s >= self.stamp_ns}
        self._since = self._last_send = float(now)

    def arrive(self, name: str, stamp_ns: int) -> bool:
        """Record an input message; True if it counts for the stamp being waited for."""
        if name not in self.inputs:
            return False
        stamp_ns = int(stamp_ns)
        if self.stamp_ns is not None and stamp_ns < self.stamp_ns:
            self.late += 1
            return False
        self._arrived.setdefault(stamp_ns, set()).add(name)
        return stamp_ns == self.stamp_ns

    def missing(self) -> tuple[str, ...]:
        """Inputs stamped t_k that have not arrived yet."""
        got = self._arrived.get(self.stamp_ns, set()) if self.stamp_ns is not None else set()
        return tuple(n for n in self.inputs if n not in got)

    def ready(self) -> bool:
        """All inputs stamped t_k have arrived."""
        return self.stamp_ns is not None and not self.missing()

    def poll(self, now: float) -> Action:
        """Decide at wall time `now`: STEP (all arrived), TIMEOUT (give up on t_k, counted),
        RESEND (republish the t_k sensors) or WAIT."""
        if self.ready():
            return Action.STEP
        if self.timeout > 0 and now - self._since >= self.timeout:
            self.misses += 1
            return Action.TIMEOUT
        if self.resend > 0 and now - self._last_send >= self.resend:
            self._last_send = float(now)
            self.resends += 1
            return Action.RESEND
        return Action.WAIT
