"""Per-joint PI velocity loop with torque limit and anti-windup ([EAMPC] §2, Malzahn 2014).

    e = v_ref − v,   τ_u = k_p e + I + τ_ff,   τ = clip(τ_u, ±τ_max)

τ_ff is an optional feed-forward (e.g. the gravity holding torque g(q)), so the integrator
only carries what the feed-forward misses and the loop holds the arm from its first cycle.

Integrator (backward Euler, so a constant error gives τ_k = k_p e + k_i e (k+1) dt):

    back_calculation:  I ← I + dt (k_i e + k_aw (τ − τ_u))       (k_aw [1/s])
    clamping:          I ← I + dt k_i e  unless τ is saturated and e pushes further out

Both keep the integrator bounded while the torque saturates, so the loop recovers without
overshoot from wind-up. Gains from a bandwidth: for a joint inertia J, the closed loop
J v̇ = k_p e + k_i ∫e has characteristic polynomial J s² + k_p s + k_i, so k_p = 2 ζ ω J and
k_i = ω² J place both poles at natural frequency ω with damping ζ.
"""
from __future__ import annotations

import numpy as np

from flexarm_nodes.control.errors import ControlConfigError

ANTI_WINDUP = ('back_calculation', 'clamping')


def gains_from_bandwidth(inertia, bandwidth_hz: float,
                         damping: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """(k_p, k_i) placing the PI + inertia poles at ω = 2π·bandwidth_hz, damping ζ."""
    J = np.asarray(inertia, dtype=float)
    if not (bandwidth_hz > 0 and damping > 0):
        raise ControlConfigError(f'bandwidth {bandwidth_hz!r} Hz and damping {damping!r} '
                                 'must be > 0')
    w = 2 * np.pi * bandwidth_hz
    return 2 * damping * w * J, w * w * J


class PIVelocityLoop:
    """PI velocity control of n joints (arrays of length n for every gain)."""

    def __init__(self, kp, ki, torque_limit, *, anti_windup: str = 'back_calculation',
                 k_aw=None) -> None:
        self.kp = np.atleast_1d(np.asarray(kp, dtype=float)).copy()
        n = self.kp.size
        self.ki = np.broadcast_to(np.asarray(ki, dtype=float), (n,)).copy()
        self.torque_limit = np.broadcast_to(np.asarray(torque_limit, dtype=float),
                                            (n,)).copy()
        if anti_windup not in ANTI_WINDUP:
            raise ControlConfigError(f'anti_windup = {anti_windup!r}: expected one of '
                                     + ', '.join(ANTI_WINDUP))
        if np.any(self.kp < 0) or np.any(self.ki < 0) or np.any(self.torque_limit <= 0):
            raise ControlConfigError('PI gains must be >= 0 and torque limits > 0; got '
                                     f'kp={self.kp}, ki={self.ki}, limit={self.torque_limit}')
        self.anti_windup = anti_windup
        if k_aw is None:  # tracking time constant ~ sqrt(Ti·Td) rule -> use k_i / k_p
            k_aw = np.where(self.kp > 0, self.ki / np.where(self.kp > 0, self.kp, 1.0), 0.0)
        self.k_aw = np.broadcast_to(np.asarray(k_aw, dtype=float), (n,)).copy()
        self.integral = np.zeros(n)
        self.saturated = np.zeros(n, dtype=bool)

    @property
    def n(self) -> int:
        return self.kp.size

    def reset(self) -> None:
        self.integral[:] = 0.0
        self.saturated[:] = False

    def set_gains(self, kp=None, ki=None) -> None:
        """Change gains bumplessly (the integrator keeps the present torque)."""
        if kp is not None:
            self.kp = np.broadcast_to(np.asarray(kp, dtype=float), (self.n,)).copy()
        if ki is not None:
            self.ki = np.broadcast_to(np.asarray(ki, dtype=float), (self.n,)).copy()

    def update(self, v_ref, v, dt: float, feedforward=None) -> np.ndarray:
        """Torque [N·m] for reference and measured joint velocities over a step of dt [s];
        `feedforward` [N·m] (optional) is added inside the torque limit."""
        e = np.asarray(v_ref, dtype=float) - np.asarray(v, dtype=float)
        lim = self.torque_limit
        ff = 0.0 if feedforward is None else feedforward
        if self.anti_windup == 'clamping':
            trial = self.integral + dt * self.ki * e
            tau_u = self.kp * e + trial + ff
            pushing_out = (np.abs(tau_u) > lim) & (np.sign(e) == np.sign(tau_u))
            self.integral = np.where(pushing_out, self.integral, trial)
            tau_u = self.kp * e + self.integral + ff
            tau = np.minimum(np.maximum(tau_u, -lim), lim)      # np.clip, cheaper
        else:
            ki_e = self.ki * e
            tau_u = self.kp * e + self.integral + dt * ki_e + ff
            tau = np.minimum(np.maximum(tau_u, -lim), lim)      # np.clip, cheaper
            self.integral = self.integral + dt * (ki_e + self.k_aw * (tau - tau_u))
        self.saturated = np.abs(tau_u) > lim
        return tau
