"""The [OptPZT] §3 point-to-point move: a rest-to-rest quintic plus smooth knot deviations.

    q(t) = q_s + (q_f − q_s) (10 s³ − 15 s⁴ + 6 s⁵) + d(t),   s = t / T,

where d is the quintic interpolating spline (degree 5, C⁴) through d(0) = 0,
d(t_i) = δ_i at the n interior knots t_i = i T / (n + 1) (i = 1..n) and d(T) = 0, with
ḋ = d̈ = 0 at both ends: every δ keeps the boundary conditions of the quintic (start and goal
at rest, zero acceleration). d is linear in δ, so positions, velocities and accelerations on
any time grid are q_quintic + B δ with basis matrices B built once (one spline per unit δ).
After T the move holds q_f.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.interpolate import make_interp_spline

from flexarm_msgs_py.values import Trajectory
from flexarm_nodes.errors import ConfigError


class MoveSpecError(ConfigError):
    """A move or optimiser setting is invalid; the message names it and the accepted range."""


@dataclass(frozen=True)
class KnotMove:
    """Start and goal [rad], duration T [s] and the number n of interior knots."""

    q_start: float = 0.0
    q_goal: float = math.pi / 2
    duration: float = 0.5
    n_knots: int = 10

    def __post_init__(self) -> None:
        for name in ('q_start', 'q_goal'):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and abs(v) <= 100.0):
                raise MoveSpecError(f'{name} = {v!r}: expected a finite value in '
                                    '[-100, 100] rad')
        if not (isinstance(self.duration, (int, float)) and math.isfinite(self.duration)
                and 0.01 <= self.duration <= 600.0):
            raise MoveSpecError(f'duration = {self.duration!r}: expected a value in '
                                '[0.01, 600] s')
        if isinstance(self.n_knots, bool) or not isinstance(self.n_knots, int) \
                or not 1 <= self.n_knots <= 100:
            raise MoveSpecError(f'n_knots = {self.n_knots!r}: expected an integer in '
                                '[1, 100]')

    @property
    def knot_times(self) -> np.ndarray:
        """Interior knots t_i = i T / (n + 1), i = 1..n [s]."""
        return self.duration * np.arange(1, self.n_knots + 1) / (self.n_knots + 1)


class KnotBasis:
    """q, q̇, q̈ of a KnotMove on the time grid t (module docstring): evaluate(δ) for a
    population δ (P, n) returns three (P, len(t)) arrays."""

    def __init__(self, move: KnotMove, t: np.ndarray) -> None:
        self.move = move
        self.t = np.asarray(t, dtype=float)
        T = move.duration
        s = np.clip(self.t / T, 0.0, 1.0)
        moving = self.t < T
        h = move.q_goal - move.q_start
        self.q0 = move.q_start + h * (10 * s**3 - 15 * s**4 + 6 * s**5)
        self.v0 = h * (30 * s**2 - 60 * s**3 + 30 * s**4) / T * moving
        self.a0 = h * (60 * s - 180 * s**2 + 120 * s**3) / T**2 * moving
        n = move.n_knots
        x = np.concatenate([[0.0], move.knot_times, [T]])
        y = np.zeros((n + 2, n))
        y[1:-1] = np.eye(n)
        bc = ([(1, np.zeros(n)), (2, np.zeros(n))], [(1, np.zeros(n)), (2, np.zeros(n))])
        spl = make_interp_spline(x, y, k=5, bc_type=bc)
        tm = np.clip(self.t, 0.0, T)
        self.Bq = spl(tm) * moving[:, None]          # (K, n): d = 0 after T
        self.Bv = spl(tm, 1) * moving[:, None]
        self.Ba = spl(tm, 2) * moving[:, None]

    def evaluate(self, deviations: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        D = np.atleast_2d(np.asarray(deviations, dtype=float))
        if D.shape[1] != self.move.n_knots:
            raise MoveSpecError(f'deviations: {D.shape[1]} per individual, expected '
                                f'{self.move.n_knots} (n_knots)')
        return (self.q0 + D @ self.Bq.T, self.v0 + D @ self.Bv.T, self.a0 + D @ self.Ba.T)

    def trajectory(self, deviations: np.ndarray, joint: str = 'hub',
                   points: int = 101) -> Trajectory:
        """The move for one δ as a Trajectory of `points` samples over [0, T] (positions,
        velocities, accelerations), e.g. to send to the velocity controller."""
        tt = np.linspace(0.0, self.move.duration, int(points))
        q, v, a = KnotBasis(self.move, tt).evaluate(np.asarray(deviations, float)[None])
        return Trajectory((joint,), tt, q[0][:, None], v[0][:, None], a[0][:, None])
