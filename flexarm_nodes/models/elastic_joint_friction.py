"""Piecewise joint friction, two velocity regimes ([Liang2024] eq. 3; ROS-free).

For a joint turning at speed ω (here the motor side reflected through the gear, in joint
units rad/s; the friction torque in N·m at the joint):

    f(ω) = F_c1 sign(ω) + F_v1 ω     for ω_s ≤ |ω| < ω_l     (regime 1)
    f(ω) = F_c2 sign(ω) + F_v2 ω     for |ω| ≥ ω_l           (regime 2)
    f(ω) = f(ω_s sign ω) · |ω| / ω_s  for |ω| < ω_s           (regularised sticking zone)

[Liang2024] identifies F_c1, F_v1, F_c2, F_v2 per joint and takes ω_s, ω_l as pre-identified,
without printing them. flexarm's choices, each stated in the robot file: ω_l is where the two
lines meet (so f is continuous; a robot file whose regimes do not meet there is refused),
a joint with only regime 1 identified (F_c2 = F_v2 = 0 in the paper's Table 3) uses
regime 1 at every speed, and below ω_s the Coulomb step is replaced by the straight line
through zero that joins f(±ω_s) (a simulation needs a finite slope at rest; the slope
f(ω_s)/ω_s is what the plant's step size accounts for).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class PiecewiseFriction:
    """Per-joint parameters of eq. 3 (arrays of one value per joint): Coulomb levels
    F_c1, F_c2 [N·m], viscous slopes F_v1, F_v2 [N·m·s/rad], sticking-zone half width ω_s
    [rad/s] (> 0) and regime-2 threshold ω_l [rad/s] (inf: regime 1 at every speed)."""

    coulomb1: np.ndarray
    viscous1: np.ndarray
    coulomb2: np.ndarray
    viscous2: np.ndarray
    stick_speed: np.ndarray
    regime2_speed: np.ndarray

    @staticmethod
    def off(n: int) -> PiecewiseFriction:
        """No friction on n joints."""
        z = np.zeros(n)
        return PiecewiseFriction(z, z, z, z, np.ones(n), np.full(n, np.inf))

    @property
    def n(self) -> int:
        return int(np.asarray(self.coulomb1).size)

    def torque(self, w: np.ndarray) -> np.ndarray:
        """f(ω) [N·m] for the joint speeds ω [rad/s], (n,) (module docstring)."""
        w = np.asarray(w, dtype=float)
        a = np.abs(w)
        s = np.sign(w)
        fast = a >= self.regime2_speed
        c = np.where(fast, self.coulomb2, self.coulomb1)
        v = np.where(fast, self.viscous2, self.viscous1)
        moving = s * c + v * w
        stick = (self.coulomb1 + self.viscous1 * self.stick_speed) * w / self.stick_speed
        return np.where(a < self.stick_speed, stick, moving)

    def max_slope(self) -> np.ndarray:
        """The largest ∂f/∂ω per joint [N·m·s/rad] (the sticking zone or a viscous slope):
        what bounds the plant's step on the motor side."""
        stick = (self.coulomb1 + self.viscous1 * self.stick_speed) / self.stick_speed
        return np.maximum(stick, np.maximum(self.viscous1,
                                            np.where(np.isfinite(self.regime2_speed),
                                                     self.viscous2, 0.0)))


def meeting_speed(coulomb1: float, viscous1: float, coulomb2: float,
                  viscous2: float) -> float:
    """ω_l where regime 1 and regime 2 give the same torque, F_c1 + F_v1 ω = F_c2 + F_v2 ω
    [rad/s]; inf when regime 2 is absent (F_c2 = F_v2 = 0) or the lines do not meet at a
    positive speed."""
    if coulomb2 == 0.0 and viscous2 == 0.0:
        return float('inf')
    dv = viscous1 - viscous2
    if dv == 0.0:
        return float('inf')
    w = (coulomb2 - coulomb1) / dv
    return float(w) if w > 0 else float('inf')
