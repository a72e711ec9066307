"""A private random stream for DEAP's operators, so a GA run is reproducible whatever else
runs in the process.

DEAP's selection, crossover and mutation operators draw from Python's global `random`
module. Anything else in the process that draws from it while a GA runs changes the GA's
draws: a dask.distributed worker's event loop does (it draws a few numbers a second while a
task runs in its executor thread), so the same seed gave a different move on a Dask worker
than in a local process. Here the `random` those three operator modules see is a proxy that
delegates to a per-thread ``random.Random`` while :func:`private_random` is active in that
thread, and to the global module otherwise (DEAP used outside a GA run behaves as before).
A ``random.Random(seed)`` draws exactly the sequence ``random.seed(seed)`` would, so
single-threaded results are unchanged.
"""
from __future__ import annotations

import random
import threading
from collections.abc import Iterator
from contextlib import contextmanager

from deap.tools import crossover, mutation, selection


class _ThreadRandom:
    """Module stand-in: attribute access goes to this thread's Random or to `random`."""

    def __init__(self) -> None:
        self.local = threading.local()

    def __getattr__(self, name: str):
        return getattr(getattr(self.local, 'rng', None) or random, name)


_PROXY = _ThreadRandom()


def _install() -> None:
    for module in (selection, crossover, mutation):
        if module.random is not _PROXY:
            module.random = _PROXY


@contextmanager
def private_random(seed: int) -> Iterator[random.Random]:
    """While active (in this thread), DEAP's operators draw from the returned
    ``random.Random(seed)``; the global `random` state is neither used nor changed."""
    _install()
    rng = random.Random(seed)
    previous = getattr(_PROXY.local, 'rng', None)
    _PROXY.local.rng = rng
    try:
        yield rng
    finally:
        _PROXY.local.rng = previous
