"""Wall-clock pacing helpers (times are arguments; nothing here reads a clock).

- RealtimePacer: in `realtime` mode, how many sensor periods are due at wall time `now`
  (catch up by steps; a backlog beyond `max_catchup` periods is skipped and counted as an
  overrun, so a stalled process does not fast-forward the arm; periods held on purpose — the
  plant waiting for a late command — are dropped from the schedule, so sim time slows).
- RateGate: true at most once per period (markers, status).
- RtfMeter: real-time factor Δt_sim / Δt_wall over a sliding window.
"""
from __future__ import annotations

import math
from collections import deque


class RealtimePacer:
    """Sensor samples due at wall time now: target k = floor((now − t0) / T)."""

    def __init__(self, period: float, start: float, max_catchup: int = 20) -> None:
        self.period = float(period)
        self.start = float(start)
        self.max_catchup = int(max_catchup)
        self.done = 0
        self.overruns = 0
        self.skipped = 0
        self.held = 0

    def due(self, now: float) -> int:
        """Number of periods to simulate now (caller then calls `advanced(n)`)."""
        target = math.floor((float(now) - self.start) / self.period + 1e-9)
        n = target - self.done
        if n > self.max_catchup:
            skip = n - self.max_catchup
            self.overruns += 1
            self.skipped += skip
            self.start += skip * self.period  # sim time lags wall time from now on
            n = self.max_catchup
        return max(0, n)

    def advanced(self, n: int) -> None:
        self.done += int(n)

    def hold(self, n: int) -> None:
        """`n` due periods were not simulated on purpose (the plant held sim time, e.g. for a
        late command): sim time lags wall time by n more periods, without a catch-up later."""
        if n > 0:
            self.start += int(n) * self.period
            self.held += int(n)

    def lag(self) -> float:
        """How far sim time lags wall time [s] because of holds and skips."""
        return (self.held + self.skipped) * self.period


class RateGate:
    """Fires when at least `period` has passed since it last fired (first call fires)."""

    def __init__(self, period: float) -> None:
        self.period = float(period)
        self._last: float | None = None

    def due(self, now: float) -> bool:
        if self._last is None or now - self._last >= self.period:
            self._last = float(now)
            return True
        return False


class RtfMeter:
    """Real-time factor over the last `window` wall seconds."""

    def __init__(self, window: float = 2.0) -> None:
        self.window = float(window)
        self._pts: deque[tuple[float, float]] = deque()

    def add(self, wall: float, sim: float) -> None:
        self._pts.append((float(wall), float(sim)))
        while len(self._pts) > 2 and wall - self._pts[0][0] > self.window:
            self._pts.popleft()

    def value(self) -> float:
        """Δsim / Δwall over the window (nan before two points)."""
        if len(self._pts) < 2:
            return math.nan
        (w0, s0), (w1, s1) = self._pts[0], self._pts[-1]
        return (s1 - s0) / (w1 - w0) if w1 > w0 else math.nan
