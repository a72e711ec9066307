"""Command inputs held between arrivals (zero-order hold), validated before they are kept.

A command vector that has the wrong length, unknown names or a NaN/Inf entry is dropped and
counted: it never replaces the held value, so it never reaches the model. The held value's
age (now − receipt time, in whatever clock the caller uses consistently) drives the
stale-command watchdog: age > timeout → stale (timeout 0: never stale).
"""
from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from flexarm_msgs_py.convert import order_by_names
from flexarm_msgs_py.errors import ContractError


class HeldCommand:
    """The latest valid command for a fixed set of channels."""

    def __init__(self, names: Sequence[str], what: str) -> None:
        self.names = tuple(names)
        self.what = what
        self.values = np.zeros(len(self.names))
        self.received_at: float | None = None
        self.stamp_ns: int | None = None
        self.accepted = 0
        self.dropped = 0
        self.last_error = ''

    def offer(self, names: Sequence[str], values: Sequence[float], now: float,
              stamp_ns: int | None = None) -> bool:
        """Keep `values` (given under `names`; empty names = channel order) received at `now`.

        Returns False (and counts a drop, remembering the reason) if the vector is rejected.
        """
        try:
            vec = order_by_names(list(names), list(values), self.names, self.what)
        except (ContractError, TypeError, ValueError) as err:
            self.dropped += 1
            self.last_error = str(err)
            return False
        self.values = vec
        self.received_at = float(now)
        self.stamp_ns = stamp_ns
        self.accepted += 1
        return True

    def age(self, now: float) -> float:
        """Seconds since the held value arrived (inf if none has)."""
        if self.received_at is None:
            return math.inf
        return float(now) - self.received_at

    def is_stale(self, now: float, timeout: float) -> bool:
        """True if the watchdog is on (timeout > 0) and the held value is older than timeout
        (or nothing has arrived yet)."""
        return timeout > 0 and self.age(now) > timeout

    def clear(self) -> None:
        """Forget the held value (back to zeros, never received)."""
        self.values = np.zeros(len(self.names))
        self.received_at = None
        self.stamp_ns = None
