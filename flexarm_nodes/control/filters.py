"""Discrete first-order filters used by the damping laws (inputs sampled every dt).

High-pass (removes the static strain offset, [EAMPC] eq. 1 uses zero-mean strain):
    H(s) = τ s / (τ s + 1),  τ = 1 / (2π f_c);  y_k = a (y_{k−1} + x_k − x_{k−1}),
    a = τ / (τ + dt)  (backward Euler)
Filtered differentiator (strain rate for the L-type law, [OptPZT] eq. 5):
    D(s) = s / (τ_d s + 1);  y_k = (τ_d y_{k−1} + x_k − x_{k−1}) / (τ_d + dt)
Both start from the first sample (initial output 0: no kick from a static offset).
"""
from __future__ import annotations

import numpy as np


class _FirstOrderFilter:
    """Shared state of the first-order filters: the previous input and output."""

    def __init__(self, cutoff_hz: float) -> None:
        self.cutoff_hz = float(cutoff_hz)
        self._x: np.ndarray | None = None
        self._y: np.ndarray | None = None

    def reset(self) -> None:
        self._x = self._y = None

    def step(self, x, dt: float) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        if self._x is None:
            self._x, self._y = x.copy(), np.zeros_like(x)
            return self._y.copy()
        self._y = self._update(x, dt)
        self._x = x.copy()
        return self._y.copy()

    def _update(self, x: np.ndarray, dt: float) -> np.ndarray:
        raise NotImplementedError


class HighPass(_FirstOrderFilter):
    """First-order high-pass with cutoff f_c [Hz] (f_c = 0: pass-through minus first sample)."""

    def _update(self, x: np.ndarray, dt: float) -> np.ndarray:
        if self.cutoff_hz <= 0:
            a = 1.0
        else:
            tau = 1.0 / (2 * np.pi * self.cutoff_hz)
            a = tau / (tau + dt)
        return a * (self._y + x - self._x)


class FilteredDifferentiator(_FirstOrderFilter):
    """s / (τ_d s + 1) with τ_d = 1 / (2π f_c) (f_c = inf: plain backward difference)."""

    def _update(self, x: np.ndarray, dt: float) -> np.ndarray:
        tau = 0.0 if not np.isfinite(self.cutoff_hz) else 1.0 / (2 * np.pi * self.cutoff_hz)
        return (tau * self._y + x - self._x) / (tau + dt)
