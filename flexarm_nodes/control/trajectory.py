"""Trajectory executor: a timed JointTrajectory as velocity feed-forward plus position
correction (docs/architecture.md, Algorithms; for offline trajectories such as
[OptPZT]'s and [Liang2024]'s).

The points are interpolated piecewise-polynomially through positions and, where given,
velocities and accelerations (Bernstein form, scipy BPoly.from_derivatives: quintic with
accelerations, cubic with velocities, linear with positions only). The velocity reference is

    μ(t) = q̇_d(t) + k_pos (q_d(t) − q)

A command is validated completely before anything changes: finite values, strictly
increasing times, a first point at the present position (or a first time > 0, in which case the
present position at rest is prepended), and the interpolated profile (sampled at `check_dt`)
inside the position, velocity and acceleration limits. A rejection raises TrajectoryRejected
with the reason; the previous state (idle or an active trajectory) is kept.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.interpolate import BPoly

from flexarm_msgs_py.values import Trajectory
from flexarm_nodes.control.errors import TrajectoryRejected
from flexarm_nodes.control.limits import JointLimits


@dataclass(frozen=True)
class ActiveTrajectory:
    t_start: float
    duration: float
    splines: tuple[BPoly, ...]
    velocity: tuple[BPoly, ...]
    final: np.ndarray


class TrajectoryExecutor:
    """Holds at most one active trajectory; `reference(t, q)` gives μ while it runs."""

    def __init__(self, joint_names, limits: JointLimits, *, k_pos: float = 5.0,
                 start_tolerance: float = 0.05, check_dt: float = 0.002,
                 limit_margin: float = 1.05) -> None:
        self.joint_names = tuple(joint_names)
        self.limits = limits
        self.k_pos = float(k_pos)
        self.start_tolerance = float(start_tolerance)
        self.check_dt = float(check_dt)
        self.limit_margin = float(limit_margin)
        self.active: ActiveTrajectory | None = None
        self.accepted = 0
        self.rejected = 0
        self.last_reason = ''
        self._last_desired: tuple | None = None

    def _reject(self, why: str):
        self.rejected += 1
        self.last_reason = why
        raise TrajectoryRejected(why)

    def load(self, traj: Trajectory, t_now: float, q_now, t_start: float | None = None
             ) -> ActiveTrajectory:
        """Validate and start `traj` at t_start (default t_now) from the measured q_now (None:
        not measured yet, rejected). Raises TrajectoryRejected."""
        n = len(self.joint_names)
        if q_now is None:
            self._reject('no joint_states received yet: the controller does not know where '
                         'the joints are')
        if tuple(traj.joint_names) != self.joint_names:
            unknown = [j for j in traj.joint_names if j not in self.joint_names]
            if unknown:
                self._reject(f'unknown joint {unknown[0]!r}; expected '
                             + ', '.join(self.joint_names))
            self._reject('joint names must be ' + ', '.join(self.joint_names))
        times = np.asarray(traj.times, dtype=float).reshape(-1)
        P = np.asarray(traj.positions, dtype=float)
        V = None if traj.velocities is None else np.asarray(traj.velocities, dtype=float)
        A = None if traj.accelerations is None else np.asarray(traj.accelerations, dtype=float)
        if times.size == 0:
            self._reject('trajectory has no points')
        for what, arr in (('positions', P), ('velocities', V), ('accelerations', A)):
            if arr is None:
                continue
            if arr.shape != (times.size, n):
                self._reject(f'{what}: expected {times.size} points x {n} joints, got '
                             f'shape {arr.shape}')
            if not np.all(np.isfinite(arr)):
                k, j = np.argwhere(~np.isfinite(arr))[0]
                self._reject(f'{what}[{k}][{j}] = {arr[k, j]} is not finite')
        if not np.all(np.isfinite(times)) or np.any(times < 0):
            self._reject('times must be finite and >= 0 s')
        if times.size > 1 and np.any(np.diff(times) <= 0):
            k = int(np.flatnonzero(np.diff(times) <= 0)[0]) + 1
            self._reject(f'time of point {k} ({times[k]:.6g} s) is not after point {k - 1} '
                         f'({times[k - 1]:.6g} s); times must increase strictly')
        q_now = np.asarray(q_now, dtype=float)
        if times[0] > 0:
            times = np.concatenate([[0.0], times])
            P = np.vstack([q_now, P])
            V = None if V is None else np.vstack([np.zeros(n), V])
            A = None if A is None else np.vstack([np.zeros(n), A])
        else:
            err = np.abs(P[0] - q_now)
            if np.any(err > self.start_tolerance):
                j = int(np.argmax(err))
                self._reject(f'first point of joint {self.joint_names[j]} is '
                             f'{P[0, j]:.4g} rad but the joint is at {q_now[j]:.4g} rad '
                             f'(tolerance {self.start_tolerance:g} rad)')
        if times.size == 1:
            times = np.array([0.0, 1e-3])
            P = np.vstack([P, P])
            V = None if V is None else np.vstack([V, np.zeros(n)])
            A = None if A is None else np.vstack([A, np.zeros(n)])
        splines = []
        for j in range(n):
            cols = [P[:, j]] + ([V[:, j]] if V is not None else []) + (
                [A[:, j]] if A is not None and V is not None else [])
            yi = np.stack(cols, axis=1)
            splines.append(BPoly.from_derivatives(times, yi))
        self._check_limits(times, splines)
        self.active = ActiveTrajectory(float(t_now if t_start is None else t_start),
                                       float(times[-1]), tuple(splines),
                                       tuple(s.derivative(1) for s in splines), P[-1].copy())
        self.accepted += 1
        self.last_reason = ''
        return self.active

    def _check_limits(self, times: np.ndarray, splines) -> None:
        L, m = self.limits, self.limit_margin
        ts = np.union1d(np.arange(times[0], times[-1], self.check_dt), times)
        for j, s in enumerate(splines):
            name = self.joint_names[j]
            q = s(ts)
            if np.any(q < L.position_min[j]) or np.any(q > L.position_max[j]):
                k = int(np.argmax((q < L.position_min[j]) | (q > L.position_max[j])))
                self._reject(f'joint {name} reaches {q[k]:.4g} rad at t = {ts[k]:.3g} s, '
                             f'outside [{L.position_min[j]:g}, {L.position_max[j]:g}] rad')
            v = s.derivative(1)(ts)
            if np.max(np.abs(v)) > m * L.velocity_max[j]:
                k = int(np.argmax(np.abs(v)))
                self._reject(f'joint {name} velocity {v[k]:.4g} rad/s at t = {ts[k]:.3g} s '
                             f'exceeds the limit {L.velocity_max[j]:g} rad/s')
            a = s.derivative(2)(ts)
            if np.max(np.abs(a)) > m * L.acceleration_max[j]:
                k = int(np.argmax(np.abs(a)))
                self._reject(f'joint {name} acceleration {a[k]:.4g} rad/s² at t = '
                             f'{ts[k]:.3g} s exceeds the limit {L.acceleration_max[j]:g} '
                             'rad/s²')

    def cancel(self) -> None:
        self.active = None

    def running(self, t: float) -> bool:
        a = self.active
        return a is not None and t <= a.t_start + a.duration

    def desired(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """(q_d, q̇_d) at time t (clamped to the trajectory's span)."""
        a = self.active
        if a is None:
            raise TrajectoryRejected('no active trajectory')
        last = self._last_desired
        if last is not None and last[0] == t and last[1] is a:
            return last[2], last[3]       # the same sample again (the goal monitor's)
        tau = min(max(t - a.t_start, 0.0), a.duration)
        q = np.array([float(s(tau)) for s in a.splines])
        if t - a.t_start < a.duration:
            v = np.array([float(s(tau)) for s in a.velocity])
        else:
            v = np.zeros(len(a.splines))
        self._last_desired = (t, a, q, v)
        return q, v

    def reference(self, t: float, q) -> np.ndarray:
        """μ(t) = q̇_d + k_pos (q_d − q)."""
        qd, vd = self.desired(t)
        return vd + self.k_pos * (qd - np.asarray(q, dtype=float))
