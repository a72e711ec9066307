"""Joint limits and the velocity-command shaper of velocity_controller.

The reference μ is rate-limited to the acceleration limit (so a stale μ, replaced by zero,
ramps to rest within |μ|/a_max), then the total command v = μ_s + ξ is clamped to the
velocity limit and to the braking envelope of the position limits:

    −sqrt(2 a_max (q − q_min)) ≤ v ≤ sqrt(2 a_max (q_max − q))

so a joint moving towards a limit can always stop before it (and never moves beyond it).
The damping velocity ξ is not rate-limited: it is a high-bandwidth correction of small
amplitude ([EAMPC] §2), bounded by the velocity limit and the position envelope.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from flexarm_nodes.control.errors import ControlConfigError


@dataclass(frozen=True)
class JointLimits:
    """Per-joint limits: position [rad], velocity [rad/s], acceleration [rad/s²]."""

    position_min: np.ndarray
    position_max: np.ndarray
    velocity_max: np.ndarray
    acceleration_max: np.ndarray

    @classmethod
    def build(cls, n: int, position_min=-np.inf, position_max=np.inf, velocity_max=np.inf,
              acceleration_max=np.inf) -> JointLimits:
        """Broadcast scalars/lists to n joints and validate (one-line ControlConfigError)."""
        def arr(v, what):
            a = np.asarray(v, dtype=float).reshape(-1)
            if a.size == 1:
                a = np.full(n, float(a[0]))
            if a.size != n:
                raise ControlConfigError(f'{what}: expected {n} values (one per joint) or '
                                         f'one, got {a.size}')
            if np.any(np.isnan(a)):
                raise ControlConfigError(f'{what}: NaN is not a limit')
            return a
        lo, hi = arr(position_min, 'position_min'), arr(position_max, 'position_max')
        v, a = arr(velocity_max, 'velocity_max'), arr(acceleration_max, 'acceleration_max')
        if np.any(lo >= hi):
            j = int(np.flatnonzero(lo >= hi)[0])
            raise ControlConfigError(f'joint {j + 1}: position_min {lo[j]:g} must be below '
                                     f'position_max {hi[j]:g} rad')
        if np.any(v <= 0) or np.any(a <= 0):
            raise ControlConfigError('velocity_max and acceleration_max must be > 0')
        return cls(lo, hi, v, a)

    @property
    def n(self) -> int:
        return self.velocity_max.size


class VelocityShaper:
    """Rate limiter for μ plus the velocity/position envelope of the module docstring."""

    def __init__(self, limits: JointLimits) -> None:
        self.limits = limits
        self.mu = np.zeros(limits.n)

    def reset(self, mu0=None) -> None:
        self.mu = np.zeros(self.limits.n) if mu0 is None else np.asarray(mu0, float).copy()

    def envelope(self, q) -> tuple[np.ndarray, np.ndarray]:
        """(v_low, v_high) allowed at positions q."""
        L = self.limits
        q = np.asarray(q, dtype=float)
        two_a = 2.0 * L.acceleration_max
        up = np.sqrt(two_a * np.maximum(L.position_max - q, 0.0))
        down = np.sqrt(two_a * np.maximum(q - L.position_min, 0.0))
        return np.maximum(-L.velocity_max, -down), np.minimum(L.velocity_max, up)

    def shape(self, mu_target, xi, q, dt: float) -> np.ndarray:
        """Velocity command for this step: rate-limited μ plus ξ, inside the envelope."""
        # np.minimum/np.maximum instead of np.clip: the same result (NaN propagates), a
        # fraction of np.clip's call overhead on 3-element arrays (bench/hot_paths.py)
        L = self.limits
        vmax = L.velocity_max
        target = _clip(np.asarray(mu_target, dtype=float), -vmax, vmax)
        step = L.acceleration_max * dt
        mu = self.mu + _clip(target - self.mu, -step, step)
        lo, hi = self.envelope(q)
        # the shaped reference itself respects the envelope (no wind-up against a limit)
        self.mu = _clip(mu, lo, hi)
        return _clip(self.mu + np.asarray(xi, dtype=float), lo, hi)


def _clip(x: np.ndarray, lo, hi) -> np.ndarray:
    """np.clip(x, lo, hi) for small arrays (min(max(x, lo), hi), as np.clip defines it)."""
    return np.minimum(np.maximum(x, lo), hi)
