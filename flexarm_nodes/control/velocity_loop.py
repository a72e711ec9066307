"""The velocity_controller core: reference selection, watchdogs, limits and the PI loop.

Per step (triggered by joint_states at t_k):

1. μ target: the active trajectory's μ(t) = q̇_d + k_pos (q_d − q) while it runs (and its
   final position held afterwards until a new μ arrives); else the latest μ if fresh; else 0.
2. ξ: the latest damping velocity if fresh, else dropped (0).
3. v_cmd = shaper(μ target, ξ, q): μ rate-limited at a_max, velocity and position envelope.
4. τ = PI(v_cmd − q̇) + g(q), torque-limited with anti-windup, where g is the optional gravity
   feed-forward (control/gravity.py): the arm is held from the first cycle, bumplessly. A
   non-finite τ is never returned.

A stale μ (older than reference_timeout, 0 = never stale) therefore ramps to zero within
|μ| / a_max after the timeout.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from flexarm_msgs_py.values import Trajectory
from flexarm_nodes.control.limits import JointLimits, VelocityShaper
from flexarm_nodes.control.pi import PIVelocityLoop
from flexarm_nodes.control.trajectory import TrajectoryExecutor
from flexarm_nodes.control.watchdog import InputWatchdog


@dataclass(frozen=True)
class LoopOutput:
    """One step's result: torque [N·m], velocity command [rad/s], and where μ came from."""

    torque: np.ndarray
    v_cmd: np.ndarray
    source: str          # 'trajectory', 'hold', 'reference', 'stale', 'none'
    damping_used: bool


class VelocityController:
    """Reference handling plus PI velocity loop for n joints (module docstring)."""

    def __init__(self, joint_names, pi: PIVelocityLoop, limits: JointLimits, *,
                 reference_timeout: float = 0.5, damping_timeout: float = 0.05,
                 k_pos: float = 5.0, start_tolerance: float = 0.05,
                 gravity=None) -> None:
        self.joint_names = tuple(joint_names)
        self.pi = pi
        self.limits = limits
        self.shaper = VelocityShaper(limits)
        self.ref_watchdog = InputWatchdog(reference_timeout)
        self.damp_watchdog = InputWatchdog(damping_timeout)
        self.executor = TrajectoryExecutor(joint_names, limits, k_pos=k_pos,
                                           start_tolerance=start_tolerance)
        n = len(self.joint_names)
        self.mu = np.zeros(n)
        self.xi = np.zeros(n)
        self._hold = False
        self.nonfinite_outputs = 0
        self.gravity = gravity          # callable q -> holding torque [N·m], or None

    @property
    def n(self) -> int:
        return len(self.joint_names)

    def reset(self) -> None:
        self.pi.reset()
        self.shaper.reset()
        self.ref_watchdog.clear()
        self.damp_watchdog.clear()
        self.executor.cancel()
        self._hold = False
        self.mu[:] = 0.0
        self.xi[:] = 0.0

    def set_reference(self, t: float, mu) -> None:
        """A validated μ [rad/s] arrived at t. Ends a finished trajectory's position hold."""
        self.mu = np.asarray(mu, dtype=float).copy()
        self.ref_watchdog.feed(t)
        if self._hold and not self.executor.running(t):
            self._hold = False
            self.executor.cancel()

    def set_damping(self, t: float, xi) -> None:
        """A validated ξ [rad/s] arrived at t."""
        self.xi = np.asarray(xi, dtype=float).copy()
        self.damp_watchdog.feed(t)

    def load_trajectory(self, traj: Trajectory, t: float, q, t_start: float | None = None):
        """Validate and start a trajectory (raises TrajectoryRejected; nothing changes then)."""
        active = self.executor.load(traj, t, q, t_start)
        self._hold = True
        return active

    def step(self, t: float, dt: float, q, v) -> LoopOutput:
        q = np.asarray(q, dtype=float)
        v = np.asarray(v, dtype=float)
        if self.executor.active is not None and self._hold:
            mu_t = self.executor.reference(t, q)
            source = 'trajectory' if self.executor.running(t) else 'hold'
        elif self.ref_watchdog.fresh(t):
            mu_t, source = self.mu, 'reference'
        else:
            mu_t = np.zeros(self.n)
            source = 'stale' if self.ref_watchdog.last is not None else 'none'
        damping = self.damp_watchdog.fresh(t)
        xi = self.xi if damping else np.zeros(self.n)
        v_cmd = self.shaper.shape(mu_t, xi, q, dt)
        ff = self.gravity(q) if self.gravity is not None else None
        tau = self.pi.update(v_cmd, v, dt, ff)
        if not np.all(np.isfinite(tau)):
            self.nonfinite_outputs += 1
            self.pi.reset()
            tau = np.zeros(self.n) if ff is None else np.clip(ff, -self.pi.torque_limit,
                                                               self.pi.torque_limit)
        return LoopOutput(tau, v_cmd, source, damping)
