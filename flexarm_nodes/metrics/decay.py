"""Decay of an isolated disturbance response: how fast the hit dies out, not what follows.

The disturbance's own response d(t) = δ_hit(t) − δ_quiet(t) (the same run with and without
the initial deflection, [EAMPC] Fig. 5 compares the decay of the plane-1 disturbance) starts
with the hit's oscillation, but later also holds the small difference the hit made to the
motion (a planner that reacts to q, strain feedback through ξ). A settling time to a fixed
threshold counts that later difference; the first-passage figures below stop at the first
moment the hit's oscillation has died out:

- a₀ = max |d| over the first window [t_hit, t_hit + W) (W about one period of the mode);
- decay time T_f = t* − t_hit, t* the first sample time after which |d| < f·a₀ for a whole
  window W (for d = a e^{−σt} sin ωt, whose first peak a₀ is at a quarter period T/4,
  T_f ≈ T/4 + ln(1/f)/σ, to within half a period);
- decay rate σ [1/s]: least-squares slope of log(window envelope) over the windows before
  the first one below f·a₀ (`control.closed_loop.decay_rate`); T_f and σ agree when the
  envelope is exponential.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from flexarm_nodes.control.closed_loop import decay_rate


@dataclass(frozen=True)
class IsolatedDecay:
    """First-passage decay of a disturbance response (module docstring)."""

    peak: float              # a₀, same unit as d
    decay_time_s: float      # T_f; inf if |d| never stays below f·a₀ for a window
    decay_rate: float        # σ [1/s]; 0 if fewer than 2 windows above f·a₀
    fraction: float          # f


def isolated_decay(t: np.ndarray, d: np.ndarray, t_hit: float = 0.0, fraction: float = 0.1,
                   window: float = 0.4) -> IsolatedDecay:
    """First-passage decay of d after t_hit (module docstring). Raises ValueError for
    mismatched arrays, a fraction outside (0, 1) or a window that is not positive."""
    t = np.asarray(t, dtype=float)
    d = np.asarray(d, dtype=float)
    if t.shape != d.shape or t.ndim != 1:
        raise ValueError(f'isolated_decay: t {t.shape} and d {d.shape} must be equal 1-D')
    if not 0.0 < fraction < 1.0:
        raise ValueError(f'isolated_decay: fraction = {fraction!r}: must be in (0, 1)')
    if not window > 0.0:
        raise ValueError(f'isolated_decay: window = {window!r} s: must be > 0')
    m = t >= t_hit
    tt, dd = t[m], np.abs(d[m])
    if tt.size < 2:
        return IsolatedDecay(math.nan, math.inf, 0.0, fraction)
    step = float(np.median(np.diff(tt)))
    n = max(1, int(round(window / step)))
    a0 = float(np.max(dd[:n]))
    if a0 <= 0.0:
        return IsolatedDecay(0.0, 0.0, 0.0, fraction)
    floor = fraction * a0
    above = dd >= floor
    # first i with no sample >= floor in [i, i + n): a sliding count of samples above
    counts = np.convolve(above.astype(int), np.ones(n, dtype=int), 'valid')
    quiet = np.flatnonzero(counts == 0)
    t_star = float(tt[quiet[0]]) - t_hit if quiet.size else math.inf
    sigma = decay_rate(tt, d[m], t_from=t_hit, floor=floor, window=window)
    return IsolatedDecay(a0, t_star, sigma, fraction)
