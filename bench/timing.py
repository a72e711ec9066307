"""Timing helper shared by the bench scripts (a sibling module, imported from bench/)."""
from __future__ import annotations

import math
import signal
import statistics
import time
from collections.abc import Callable


class BenchTimeout(TimeoutError):
    """A bench ran past its own time limit (its process groups stop their children)."""


def arm_time_limit(seconds: float, what: str) -> None:
    """End this bench with BenchTimeout after `seconds` of wall time (0 = no limit). The
    exception unwinds through every ProcessGroup context, so no node outlives the bench
    (and children get SIGTERM from the kernel if the bench itself is killed)."""
    if seconds <= 0:
        return

    def expired(signum, frame):
        raise BenchTimeout(f'{what}: time limit of {seconds:g} s reached')

    signal.signal(signal.SIGALRM, expired)
    signal.alarm(max(1, math.ceil(seconds)))


def time_call(fn: Callable[[], object], calls: int, repeats: int) -> float:
    """Median over `repeats` of the mean µs per call of `calls` calls of fn()."""
    out = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(calls):
            fn()
        out.append((time.perf_counter() - t0) / calls * 1e6)
    return statistics.median(out)
