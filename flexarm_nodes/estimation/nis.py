"""Normalised innovation squared (NIS) monitoring of a Kalman filter.

NIS_k = ν_kᵀ S_k⁻¹ ν_k with innovation ν_k and its covariance S_k. For a consistent filter
NIS is χ²(m)-distributed (m = measurement dimension), so the mean over a window of N samples
lies within [χ²_{α/2}(N m), χ²_{1−α/2}(N m)] / N with probability 1 − α (Bar-Shalom et al.,
"Estimation with Applications to Tracking and Navigation", §5.4).
"""
from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np
from scipy.stats import chi2


@dataclass(frozen=True)
class NisSummary:
    """Windowed NIS statistics: mean, the (low, high) consistency bounds, count, verdict."""

    mean: float
    low: float
    high: float
    samples: int
    consistent: bool


class NisMonitor:
    """Moving-window mean of NIS against its χ² bounds."""

    def __init__(self, dim: int, window: int = 500, alpha: float = 0.05) -> None:
        self.dim, self.window, self.alpha = int(dim), int(window), float(alpha)
        self._buf: deque[float] = deque(maxlen=self.window)
        self._sum = 0.0
        self.total = 0

    def add(self, innovation: np.ndarray, S_inv: np.ndarray) -> float:
        """Record one innovation; returns its NIS."""
        nu = np.asarray(innovation, dtype=float).reshape(-1)
        value = float(nu @ S_inv @ nu)
        if len(self._buf) == self.window:
            self._sum -= self._buf[0]
        self._buf.append(value)
        self._sum += value
        self.total += 1
        return value

    def summary(self) -> NisSummary:
        n = len(self._buf)
        if n == 0:
            return NisSummary(float('nan'), float('nan'), float('nan'), 0, True)
        dof = n * self.dim
        low = chi2.ppf(self.alpha / 2, dof) / n
        high = chi2.ppf(1 - self.alpha / 2, dof) / n
        mean = self._sum / n
        return NisSummary(mean, float(low), float(high), n, bool(low <= mean <= high))
