"""A straight Cartesian line of the flange at constant orientation, as a joint trajectory
through inverse kinematics ([Liang2024] §4.2: P1 → P2 at 200 mm/s; ROS-free).

Speed profile along the line (length L, cruise speed V, ramp time T_r): a cosine ramp up,
a cruise and the mirrored ramp down,

    v(t) = V (1 − cos(π t / T_r)) / 2      0 ≤ t ≤ T_r
    v(t) = V                              T_r ≤ t ≤ T − T_r
    v(t) = V (1 − cos(π (T − t) / T_r)) / 2,   T = L / V + T_r,

so velocity and acceleration are continuous and zero at both ends (the path acceleration
peaks at π V / (2 T_r); the jerk steps at the ramp ends). The paper calls its profile an
"S-shaped" speed curve without giving its parameters; this is one of that kind.

Inverse kinematics: damped least squares on the flange pose error (position and
orientation, pinocchio's frame Jacobian in the world-aligned frame),

    Δq = Jᵀ (J Jᵀ + λ² I)⁻¹ e,   e = [p* − p;  log₃(R* Rᵀ)],

iterated from the previous sample's solution until ‖e‖ < tol. A target out of reach is a
CartesianLineError naming the sample and the remaining error.
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from flexarm_msgs_py.values import Trajectory
from flexarm_nodes.errors import ConfigError


class CartesianLineError(ConfigError):
    """A line that cannot be planned (bad speed, ramp, points, or a point out of reach);
    one line naming the value and the accepted range."""


@dataclass(frozen=True)
class LineProfile:
    """Path length L [m], cruise speed V [m/s], ramp time T_r [s] (module docstring)."""

    length: float
    speed: float
    ramp: float

    @property
    def duration(self) -> float:
        return self.length / self.speed + self.ramp

    def sample(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(s, ṡ, s̈) along the line [m, m/s, m/s²] at times t (clipped to [0, T])."""
        T, V, Tr = self.duration, self.speed, self.ramp
        t = np.clip(np.asarray(t, dtype=float), 0.0, T)
        w = math.pi / Tr
        up, down = t < Tr, t > T - Tr
        td = T - t
        s = V * (t - 0.5 * Tr)
        s = np.where(up, 0.5 * V * (t - np.sin(w * t) / w), s)
        s = np.where(down, self.length - 0.5 * V * (td - np.sin(w * td) / w), s)
        v = np.where(up, 0.5 * V * (1 - np.cos(w * t)),
                     np.where(down, 0.5 * V * (1 - np.cos(w * td)), V))
        a = np.where(up, 0.5 * V * w * np.sin(w * t),
                     np.where(down, -0.5 * V * w * np.sin(w * td), 0.0))
        return s, v, a


def line_profile(p_from, p_to, speed: float, ramp: float) -> LineProfile:
    """The profile of the line p_from → p_to [m] at `speed` [m/s] with `ramp` [s] (ramps no
    longer than half the move; CartesianLineError otherwise)."""
    a, b = np.asarray(p_from, float).reshape(-1), np.asarray(p_to, float).reshape(-1)
    if a.size != 3 or b.size != 3 or not (np.all(np.isfinite(a)) and np.all(np.isfinite(b))):
        raise CartesianLineError('line end points: expected two finite 3-vectors [m]')
    L = float(np.linalg.norm(b - a))
    if not 1e-4 <= L <= 10.0:
        raise CartesianLineError(f'line length {L:g} m: expected a value in [0.0001, 10] m')
    if not (math.isfinite(speed) and 1e-3 <= speed <= 5.0):
        raise CartesianLineError(f'--speed {speed * 1e3:g} mm/s: expected a value in '
                                 '[1, 5000] mm/s')
    if not (math.isfinite(ramp) and 0.01 <= ramp <= L / speed):
        raise CartesianLineError(f'--ramp {ramp:g} s: expected a value in [0.01, '
                                 f'{L / speed:.4g}] s (at most the cruise time L/V)')
    return LineProfile(L, float(speed), float(ramp))


def flange_pose(model: pin.Model, frame: str, q) -> pin.SE3:
    """World placement of `frame` at joint positions q (rigid forward kinematics)."""
    d = model.createData()
    pin.framesForwardKinematics(model, d, np.asarray(q, dtype=float))
    return pin.SE3(d.oMf[model.getFrameId(frame)])


def solve_ik(model: pin.Model, frame: str, target: pin.SE3, q0, *, damping: float = 1e-3,
             tol: float = 1e-10, max_iter: int = 200) -> tuple[np.ndarray, float]:
    """Joint positions placing `frame` at `target` by damped least squares from q0 (module
    docstring); returns (q, final error norm)."""
    d = model.createData()
    fid = model.getFrameId(frame)
    q = np.asarray(q0, dtype=float).copy()
    lam2 = damping ** 2
    err = np.inf
    for _ in range(max_iter):
        pin.framesForwardKinematics(model, d, q)
        M = d.oMf[fid]
        e = np.concatenate([target.translation - M.translation,
                            pin.log3(target.rotation @ M.rotation.T)])
        err = float(np.linalg.norm(e))
        if err < tol:
            break
        J = pin.computeFrameJacobian(model, d, q, fid, pin.LOCAL_WORLD_ALIGNED)
        q = q + J.T @ np.linalg.solve(J @ J.T + lam2 * np.eye(6), e)
    return q, err


@dataclass(frozen=True)
class CartesianLine:
    """A planned line: the joint trajectory (positions from IK, velocities and accelerations
    by J⁻¹ and its derivative, sampled every dt), the Cartesian path P(t) [m] of the flange at
    the same times, and the profile."""

    trajectory: Trajectory
    path: np.ndarray
    profile: LineProfile
    frame: str


def plan_line(model: pin.Model, joint_names: Sequence[str], frame: str, q_start,
              p_to, speed: float, ramp: float, dt: float, ik_tol: float = 1e-6
              ) -> CartesianLine:
    """The straight line of `frame` from its pose at q_start to the point p_to [m], keeping
    the start orientation, at `speed` [m/s] with cosine ramps of `ramp` [s], sampled every
    ~dt [s]. Velocities q̇ = J⁺ ẋ and accelerations by central differences of q̇ (one-sided
    at the ends, which are at rest)."""
    if not (math.isfinite(dt) and 1e-4 <= dt <= 0.1):
        raise CartesianLineError(f'--dt {dt:g} s: expected a value in [0.0001, 0.1] s')
    start = flange_pose(model, frame, q_start)
    p0 = np.array(start.translation)
    p1 = np.asarray(p_to, dtype=float).reshape(-1)
    prof = line_profile(p0, p1, speed, ramp)
    T = prof.duration
    t = np.linspace(0.0, T, max(int(math.ceil(T / dt - 1e-9)), 1) + 1)
    s, sd, _ = prof.sample(t)
    u = (p1 - p0) / prof.length
    path = p0[None, :] + s[:, None] * u[None, :]
    d = model.createData()
    fid = model.getFrameId(frame)
    q = np.asarray(q_start, dtype=float).copy()
    Q, QD = np.zeros((t.size, q.size)), np.zeros((t.size, q.size))
    for k in range(t.size):
        q, err = solve_ik(model, frame, pin.SE3(start.rotation, path[k]), q)
        if err > ik_tol:
            raise CartesianLineError(f'line point {k} at t = {t[k]:.3f} s, {path[k].tolist()}'
                                     f' m: out of reach (IK error {err:.3g} > {ik_tol:g})')
        Q[k] = q
        pin.framesForwardKinematics(model, d, q)
        J = pin.computeFrameJacobian(model, d, q, fid, pin.LOCAL_WORLD_ALIGNED)
        QD[k] = np.linalg.solve(J, np.concatenate([sd[k] * u, np.zeros(3)]))
    QDD = np.gradient(QD, t, axis=0)
    QD[0] = QD[-1] = 0.0
    QDD[0] = QDD[-1] = 0.0
    return CartesianLine(Trajectory(tuple(joint_names), t, Q, QD, QDD), path, prof, frame)
