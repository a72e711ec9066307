"""The stale-command brake: drive every joint's velocity to zero within its torque limit.

Velocity-to-zero PI law per joint (the velocity loop of a servo with reference 0), evaluated
once per sensor period T and held over it:

    τ = sat(g(q) − K_d q̇ − K_i ∫ q̇ dt, ±τ_max),   K_d = 2 ζ ω J,   K_i = ω² J,
    ω = 2π f_b, ζ = 1

J is the joint's effective inertia (diagonal of the linearised mass matrix at engagement),
f_b the brake bandwidth, g(q) the static holding torque when the plant provides it
(``gravity_torque(q)``, else 0). The integral term holds the joint where it came to rest
(and absorbs what g misses); it is frozen while the torque saturates (anti-windup). A joint
moving at v_0 therefore stops after ≈ J v_0 / τ_max (torque-limited phase) plus a few
1/(ω ζ).
"""
from __future__ import annotations

import numpy as np


class BrakeLaw:
    """Velocity-to-zero PI torque law for the stale-command safe behaviour."""

    def __init__(self, inertia: np.ndarray, torque_limit: np.ndarray, bandwidth_hz: float,
                 damping_ratio: float = 1.0) -> None:
        self.inertia = np.asarray(inertia, dtype=float).copy()
        self.limit = np.asarray(torque_limit, dtype=float).copy()
        w = 2 * np.pi * float(bandwidth_hz)
        self.kd = 2 * damping_ratio * w * self.inertia
        self.ki = w * w * self.inertia
        self.integral = np.zeros_like(self.inertia)
        self.engaged = False

    def reset(self) -> None:
        """Start a new braking episode (integral cleared)."""
        self.integral[:] = 0.0
        self.engaged = False

    def torque(self, dq: np.ndarray, dt: float, hold: np.ndarray | float = 0.0) -> np.ndarray:
        """Brake torque [N·m] for joint velocities dq [rad/s], held for the next dt [s];
        `hold` = static holding torque g(q) [N·m] (feed-forward)."""
        self.engaged = True
        raw = hold - self.kd * dq - self.ki * self.integral
        tau = np.clip(raw, -self.limit, self.limit)
        free = tau == raw  # not saturated: integrate (anti-windup)
        self.integral = self.integral + np.where(free, dq * dt, 0.0)
        return tau
