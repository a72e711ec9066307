"""Gravity feed-forward for the velocity loop: the torque g(q) that holds the arm at rest.

With τ = PI(v_ref − v) + g(q) the velocity loop holds the arm against gravity from its first
cycle (a controller that starts, restarts or takes over from the plant's brake does not let
the arm sag while its integrator winds up); the integrator carries only what g misses.

An exact g(q) can be costly (tudora3's includes the static bending of the elastic links, a
Newton solve of ≈ 0.25 ms), so :class:`GravityFeedForward` evaluates it only when the joints
moved more than `refresh` [rad] (∞-norm) from where it last did, and holds the value between:
the feed-forward error is then at most max‖∂g/∂q‖·refresh (≈ 0.07 N·m on tudora3 with the
default 0.01 rad), which the PI integrator removes.
"""
from __future__ import annotations

from collections.abc import Callable

import numpy as np

from flexarm_nodes.control.errors import ControlConfigError


class GravityFeedForward:
    """g(q) [N·m] from `fn(q)`, refreshed when q moved more than `refresh` [rad]."""

    def __init__(self, fn: Callable[[np.ndarray], np.ndarray], n: int,
                 refresh: float = 0.01) -> None:
        if not (refresh >= 0 and np.isfinite(refresh)):
            raise ControlConfigError(f'gravity refresh = {refresh!r}: must be >= 0 rad')
        self.fn = fn
        self.n = int(n)
        self.refresh = float(refresh)
        self._q: np.ndarray | None = None
        self._g = np.zeros(self.n)
        self.evaluations = 0

    def __call__(self, q) -> np.ndarray:
        q = np.asarray(q, dtype=float)
        if self._q is None or float(np.max(np.abs(q - self._q))) > self.refresh:
            g = np.asarray(self.fn(q), dtype=float).reshape(-1)
            if g.shape != (self.n,):
                raise ControlConfigError(f'gravity torque: expected {self.n} values, got '
                                         f'{g.size}')
            # a non-finite model value never reaches the torque: keep the last good one
            if np.all(np.isfinite(g)):
                self._g = g
            self._q = q.copy()
            self.evaluations += 1
        return self._g
