"""Stale-input watchdog: an input older than its timeout is stale (0 disables the timeout).

Times are the node's clock (sim time under lockstep) passed in by the caller; the core never
reads a clock (ros2_controllers' cmd_vel_timeout convention).
"""
from __future__ import annotations

import math


class InputWatchdog:
    """Remembers when an input last arrived and answers whether it is stale at time t."""

    def __init__(self, timeout: float) -> None:
        self.timeout = float(timeout)
        self.last: float | None = None
        self.stale_events = 0
        self._was_stale = False

    def feed(self, t: float) -> None:
        """The input arrived at time t [s]."""
        self.last = float(t)

    def clear(self) -> None:
        self.last = None

    def fresh(self, t: float) -> bool:
        """True if an input arrived and is not older than the timeout (timeout 0: any age)."""
        if self.last is None:
            return False
        if self.timeout <= 0 or math.isinf(self.timeout):
            ok = True
        else:
            ok = (t - self.last) <= self.timeout
        if not ok and not self._was_stale:
            self.stale_events += 1
        self._was_stale = not ok
        return ok
