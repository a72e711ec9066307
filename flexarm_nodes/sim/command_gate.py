"""Realtime command gate: the plant integrates only while its torque loop keeps up.

In `realtime` the plant publishes sample k (stamp t_k) and integrates [t_k, t_{k+1}) with the
motor torque it holds. If the controller falls behind (a loaded machine, a CPU hog, a
controller process at the wrong priority), integrating on regardless means integrating over
periods with a command computed from an ever older state — a loop delay that grows with the
load until the closed loop goes unstable. The gate bounds that delay instead:

    [t_k, t_{k+1}) is integrated only once a motor_effort stamped ≥ t_{k−L} has arrived

with L = `max_lag` samples (L = 1: the answer to this sample or the one before). While it
waits, sim time stands still: the plant slows its sim time rather than integrating stale
commands (the real-time factor drops below 1 and the plant reports it). A command stream
that stays silent for `wait_s` of wall time is *absent* (no controller, or a dead one): the
gate then lets the plant run at wall pace, where the stale-command watchdog brakes the arm to
rest; any answer makes the stream present again (a controller that starts, restarts or
catches up), and the plant then waits for it to come within the lag.

Times are arguments (wall seconds and sim nanoseconds); nothing here reads a clock.
"""
from __future__ import annotations


class CommandGate:
    """Whether the plant may integrate past t_k (module docstring).

    period_ns: sensor period T [ns]; max_lag: L [samples], ≥ 0; wait_s: wall seconds without
    the needed answer after which the stream counts as absent (> 0).
    """

    def __init__(self, period_ns: int, max_lag: int = 1, wait_s: float = 0.1) -> None:
        if max_lag < 0:
            raise ValueError(f'max_lag = {max_lag!r}: must be >= 0 samples')
        if not wait_s > 0:
            raise ValueError(f'wait_s = {wait_s!r}: must be > 0 s')
        self.period_ns = int(period_ns)
        self.max_lag = int(max_lag)
        self.wait_s = float(wait_s)
        self.last_answer_ns: int | None = None
        self.absent = True            # nothing answered yet: run at wall pace (brake)
        self._waiting_since: float | None = None
        self.waits = 0                # episodes the plant held sim time for an answer
        self.waited_s = 0.0           # wall time spent holding
        self.absent_events = 0        # times the command stream was declared absent

    def answered(self, stamp_ns: int) -> None:
        """A valid motor_effort stamped `stamp_ns` (sim time, ns) arrived."""
        if self.last_answer_ns is None or stamp_ns > self.last_answer_ns:
            self.last_answer_ns = int(stamp_ns)
        self.absent = False           # the stream is there: hold sim time for it again

    def _in_lag(self, t_k_ns: int) -> bool:
        return self.last_answer_ns is not None and \
            self.last_answer_ns >= t_k_ns - self.max_lag * self.period_ns

    def may_step(self, t_k_ns: int, now: float) -> bool:
        """May the plant integrate [t_k, t_{k+1}) at wall time `now`?"""
        if self._in_lag(t_k_ns):
            self.absent = False
            self._end_wait(now)
            return True
        if self.absent:
            return True
        if self._waiting_since is None:
            self._waiting_since = float(now)
            self.waits += 1
            return False
        if now - self._waiting_since >= self.wait_s:
            self.absent = True
            self.absent_events += 1
            self._end_wait(now)
            return True
        return False

    @property
    def waiting(self) -> bool:
        """True while sim time is held for an answer."""
        return self._waiting_since is not None

    def _end_wait(self, now: float) -> None:
        if self._waiting_since is not None:
            self.waited_s += max(0.0, float(now) - self._waiting_since)
            self._waiting_since = None
