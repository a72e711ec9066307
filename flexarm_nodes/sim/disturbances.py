"""External wrench pulses: each acts from its start time for a fixed duration."""
from __future__ import annotations

from dataclasses import dataclass

from flexarm_msgs_py.values import Wrench


@dataclass(frozen=True)
class Pulse:
    """A wrench applied on [start, end) [s, sim time]."""

    wrench: Wrench
    start: float
    end: float


class PulseQueue:
    """Pending and active disturbance pulses."""

    def __init__(self) -> None:
        self.pulses: list[Pulse] = []
        self.count = 0

    def add(self, wrench: Wrench, start: float, duration: float) -> Pulse:
        """Schedule `wrench` on [start, start + duration)."""
        pulse = Pulse(wrench, float(start), float(start) + float(duration))
        self.pulses.append(pulse)
        self.count += 1
        return pulse

    def active(self, t: float) -> tuple[Wrench, ...]:
        """Wrenches acting at time t."""
        return tuple(p.wrench for p in self.pulses if p.start <= t < p.end)

    def edges(self, t0: float, t1: float) -> list[float]:
        """Start/end times strictly inside (t0, t1), sorted (where the active set changes)."""
        return sorted({e for p in self.pulses for e in (p.start, p.end) if t0 < e < t1})

    def prune(self, t: float) -> None:
        """Forget pulses that ended at or before t."""
        self.pulses = [p for p in self.pulses if p.end > t]
