"""Online settling of the strain after a move (`flexarm execute`), numpy in, numbers out.

Samples (t, δ per gauge [µε]) arrive one by one; t is the measurement stamp [s]. After the
move ends at t_e the strain counts as settled once a window of `hold` seconds, wholly after
t_e, has every gauge within `threshold` of its window mean δ̄_w:

    max_{t ∈ [t_last − hold, t_last]} |δ(t) − δ̄_w| < ε    for every gauge.

Then, with δ̄ = δ̄_w as the static offset (gravity, gauge offset), the settling time and the
residual peak of run_metrics ([OptPZT] §5: 0.1 V = 1 µε on piezo_link) are, per gauge,

    T_s = (first t ≥ t_e after which |δ − δ̄| < ε for good) − t_e,
    peak = max_{t ≥ t_e} |δ(t) − δ̄|,

and the report gives the worst gauge (the longest T_s, the largest peak).
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from flexarm_nodes.errors import ConfigError
from flexarm_nodes.metrics.run_metrics import residual_peak, settling_time


@dataclass(frozen=True)
class SettleResult:
    """settling_time [s] after the move end (None: not settled), residual_peak [µε], the
    gauges they belong to, the offsets δ̄ used [µε] and how long was watched after t_e [s]."""

    settling_time: float | None
    settling_gauge: str
    residual_peak: float
    peak_gauge: str
    offsets: tuple[float, ...]
    watched: float


class SettleWatch:
    """Feed `add(t, strain)`; `settled` turns True once the criterion of the module
    docstring holds; `result()` at any time (not settled: offsets from the latest window)."""

    def __init__(self, gauges: Sequence[str], t_end: float, threshold: float = 1.0,
                 hold: float = 1.0) -> None:
        if not (math.isfinite(threshold) and threshold > 0):
            raise ConfigError(f'threshold {threshold!r} µε: expected a finite value > 0')
        if not (math.isfinite(hold) and 0 < hold <= 60):
            raise ConfigError(f'hold {hold!r} s: expected a value in (0, 60] s')
        self.gauges = tuple(gauges)
        self.t_end = float(t_end)
        self.threshold = float(threshold)
        self.hold = float(hold)
        self._t: list[float] = []
        self._x: list[np.ndarray] = []
        self._checked = -math.inf
        self.settled = False

    def add(self, t: float, strain) -> bool:
        """One sample; returns `settled`. Samples before t_e are not kept."""
        if t < self.t_end or (self._t and t <= self._t[-1]):
            return self.settled
        x = np.asarray(strain, dtype=float).reshape(-1)
        if x.size != len(self.gauges) or not np.all(np.isfinite(x)):
            return self.settled
        self._t.append(float(t))
        self._x.append(x)
        if not self.settled and t - self._checked >= 0.05 * self.hold:
            self._checked = t
            self.settled = self._window_ok()
        return self.settled

    def _window(self) -> tuple[np.ndarray, np.ndarray] | None:
        t = np.asarray(self._t)
        if t.size < 2 or t[-1] - self.hold < self.t_end:
            return None
        k = int(np.searchsorted(t, t[-1] - self.hold))
        return t, np.asarray(self._x[k:])

    def _window_ok(self) -> bool:
        w = self._window()
        if w is None:
            return False
        x = w[1]
        return bool(np.all(np.max(np.abs(x - x.mean(axis=0)), axis=0) < self.threshold))

    def result(self) -> SettleResult:
        t = np.asarray(self._t)
        X = np.asarray(self._x).reshape(t.size, len(self.gauges))
        if t.size == 0:
            return SettleResult(None, '', math.nan, '', (), 0.0)
        k = int(np.searchsorted(t, t[-1] - self.hold))
        offsets = X[k:].mean(axis=0)
        best_ts, ts_gauge, peak, peak_gauge = 0.0, '', -1.0, ''
        settled = self.settled
        for j, name in enumerate(self.gauges):
            ts = settling_time(t, X[:, j], self.threshold, self.t_end, float(offsets[j]))
            if ts is None:
                settled = False
            elif ts >= best_ts:
                best_ts, ts_gauge = ts, name
            p = residual_peak(t, X[:, j], self.t_end, float(offsets[j]))
            if p > peak:
                peak, peak_gauge = p, name
        return SettleResult(best_ts if settled else None, ts_gauge, peak, peak_gauge,
                            tuple(float(v) for v in offsets), float(t[-1] - self.t_end))
