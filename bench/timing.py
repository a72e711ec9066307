"""Timing helper shared by the bench scripts (a sibling module, imported from bench/)."""
from __future__ import annotations

import statistics
import time
from collections.abc import Callable


def time_call(fn: Callable[[], object], calls: int, repeats: int) -> float:
    """Median over `repeats` of the mean µs per call of `calls` calls of fn()."""
    out = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(calls):
            fn()
        out.append((time.perf_counter() - t0) / calls * 1e6)
    return statistics.median(out)
