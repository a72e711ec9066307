"""Shaper calibration: remaining vibration against frequency error and added move time, per
shaper, and the recommendation of `flexarm calibrate-shaper` (docs/offline.md).

For modes (f_k, ζ_k) and a shaper designed at them, the frequency error e scales every true
frequency to (1 + e) f_k; the remaining vibration at e is the worst mode's
V((1 + e) ω_k, ζ_k) [% of unshaped] (:func:`flexarm_nodes.offline.shapers.residual`).
Recommendation rule: among the shapers whose worst remaining vibration within ±`robust_band`
(default ±10 %) is at most `target` (default 5 %, + 1e-6 for rounding), the shortest (least
added time; added times within 2 % of the shortest count as equal, and then the smaller worst
case wins: ZVD and EI both last about one damped period); when none qualifies, the one with
the smallest such worst case.
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from flexarm_nodes.offline.errors import ShaperError
from flexarm_nodes.offline.shaper_modes import Mode, shaper_for_modes
from flexarm_nodes.offline.shapers import SHAPERS, Shaper, residual

ROBUST_BAND = 0.10
TARGET_PERCENT = 5.0


@dataclass(frozen=True)
class ShaperScore:
    """One shaper's calibration: the shaper, the curve (errors [fraction], remaining
    vibration [%]), worst cases within ±robust_band and ±band [%], added time [s]."""

    shaper: Shaper
    errors: np.ndarray
    remaining: np.ndarray
    worst_robust: float
    worst_band: float

    @property
    def name(self) -> str:
        return self.shaper.name.split('*')[0]

    @property
    def added_s(self) -> float:
        return self.shaper.duration


@dataclass(frozen=True)
class Calibration:
    """Scores (in :data:`SHAPERS` order), the band and rule parameters, the recommended
    shaper's name and the reason in one line."""

    modes: tuple[Mode, ...]
    scores: tuple[ShaperScore, ...]
    band: float
    robust_band: float
    target: float
    recommended: str
    reason: str


def remaining_curve(shaper: Shaper, modes: Sequence[Mode], errors: np.ndarray) -> np.ndarray:
    """Worst-mode remaining vibration [%] at each frequency error (module docstring)."""
    return np.max([residual(shaper, m.frequency_hz * (1 + errors), m.damping_ratio)
                   for m in modes], axis=0)


def calibrate(modes: Sequence[Mode], band: float = 0.2, robust_band: float = ROBUST_BAND,
              target: float = TARGET_PERCENT, vtol: float = 0.05,
              points: int = 401) -> Calibration:
    """Score every shaper of :data:`SHAPERS` at `modes` over errors in [−band, band]."""
    if not (math.isfinite(band) and 0.01 <= band <= 0.9):
        raise ShaperError(f'band {band!r} outside [0.01, 0.9] (fraction of the frequency)')
    if not (math.isfinite(robust_band) and 0 < robust_band <= band):
        raise ShaperError(f'robust band {robust_band!r} outside (0, {band:g}]')
    if not modes:
        raise ShaperError('no mode to calibrate for')
    errors = np.linspace(-band, band, int(points))
    errors = np.union1d(errors, [-robust_band, 0.0, robust_band])
    inner = np.abs(errors) <= robust_band + 1e-12
    scores = []
    for kind in SHAPERS:
        s = shaper_for_modes(kind, modes, vtol)
        v = remaining_curve(s, modes, errors)
        scores.append(ShaperScore(s, errors, v, float(v[inner].max()), float(v.max())))
    good = [s for s in scores if s.worst_robust <= target + 1e-6]
    if good:
        shortest = min(s.added_s for s in good)
        best = min((s for s in good if s.added_s <= 1.02 * shortest),
                   key=lambda s: s.worst_robust)
        reason = (f'shortest shaper with at most {target:g} % remaining vibration within '
                  f'±{robust_band * 100:g} % frequency error')
    else:
        best = min(scores, key=lambda s: s.worst_robust)
        reason = (f'no shaper stays below {target:g} % within ±{robust_band * 100:g} %; '
                  'the one with the least worst case')
    return Calibration(tuple(modes), tuple(scores), float(band), float(robust_band),
                       float(target), best.name, reason)
