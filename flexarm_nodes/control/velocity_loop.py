"""The velocity_controller core: reference selection, watchdogs, limits and the PI loop.

Per step (triggered by joint_states at t_k):

1. μ target: the active trajectory's μ(t) = q̇_d + k_pos (q_d − q) while it runs (and its
   final position held afterwards until a new μ arrives); else the latest μ if fresh; else 0.
2. ξ: the latest damping velocity if fresh, else dropped (0), bounded to ±xi_max (the
   damping correction is small by design; the bound keeps a damping law that misbehaves —
   a wrong gain, a lagging node — from adding more than xi_max to the planner's motion).
3. v_cmd = shaper(μ target, ξ, q): μ rate-limited at a_max, velocity and position envelope.
4. τ = PI(v_cmd − q̇) + g(q), torque-limited with anti-windup, where g is the optional gravity
   feed-forward (control/gravity.py): the arm is held from the first cycle, bumplessly. A
   non-finite τ is never returned.

A stale μ (older than reference_timeout, 0 = never stale) therefore ramps to zero within
|μ| / a_max after the timeout.

Resume after a gap: a step whose dt exceeds `resume_gap` (the controller missed samples — a
starved process, a plant that was braking the arm meanwhile, a restarted plant) restarts the
loop bumplessly from the arm's measured state: the shaped command starts at the measured
velocity, the integrator at zero (the gravity feed-forward carries the load), and the step
uses `resume_dt` instead of the gap (integrating a long gap at once would kick the torque).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from flexarm_msgs_py.values import Trajectory
from flexarm_nodes.control.limits import JointLimits, VelocityShaper
from flexarm_nodes.control.pi import PIVelocityLoop
from flexarm_nodes.control.trajectory import TrajectoryExecutor
from flexarm_nodes.control.watchdog import InputWatchdog
from flexarm_nodes.parameters import param


@dataclass(frozen=True)
class LoopSettings:
    """Reference handling of :class:`VelocityController` (its constructor's keywords)."""

    reference_timeout: float = field(default=0.5, metadata=param(
        'μ older than this ramps to zero at the acceleration limit (0 = never stale)', 's',
        low=0.0, high=3600.0))
    damping_timeout: float = field(default=0.02, metadata=param(
        'ξ computed from a measurement older than this (against the sample being '
        'controlled) is dropped (0 = never stale)', 's', low=0.0, high=3600.0))
    damping_velocity_max: float = field(default=0.5, metadata=param(
        'bound of the damping velocity |ξ| added to μ (the damping correction is small; '
        'this is the stated margin over the planner\'s velocity limit)', 'rad/s', low=0.0,
        high=100.0))
    resume_gap: float = field(default=0.05, metadata=param(
        'a step after a gap longer than this restarts the loop from the measured velocity '
        '(integrator reset, no long-dt step; 0 = never)', 's', low=0.0, high=10.0))
    k_pos: float = field(default=5.0, metadata=param(
        'trajectory position-correction gain', '1/s', low=0.0, high=1000.0))
    start_tolerance: float = field(default=0.05, metadata=param(
        'a trajectory whose first point (at t = 0) is farther than this from the joints is '
        'rejected', 'rad', low=0.0, high=10.0))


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
                 reference_timeout: float = LoopSettings.reference_timeout,
                 damping_timeout: float = LoopSettings.damping_timeout,
                 k_pos: float = LoopSettings.k_pos,
                 start_tolerance: float = LoopSettings.start_tolerance,
                 damping_velocity_max: float = LoopSettings.damping_velocity_max,
                 resume_gap: float = LoopSettings.resume_gap,
                 gravity=None, resume_dt: float = 0.002) -> None:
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
        self.xi_max = float(damping_velocity_max)     # bound of |ξ| [rad/s]
        self.resume_gap = float(resume_gap)
        self.resume_dt = float(resume_dt)
        self.resumes = 0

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

    def apply(self, pi: PIVelocityLoop, limits: JointLimits, settings: LoopSettings) -> None:
        """Swap in a new PI loop (bumpless: it takes the present integral), new limits and
        reference settings between steps; the reference, ξ and a running trajectory stay."""
        pi.integral = self.pi.integral.copy()
        self.pi = pi
        self.limits = self.shaper.limits = self.executor.limits = limits
        self.ref_watchdog.timeout = float(settings.reference_timeout)
        self.damp_watchdog.timeout = float(settings.damping_timeout)
        self.executor.k_pos = float(settings.k_pos)
        self.executor.start_tolerance = float(settings.start_tolerance)
        self.xi_max = float(settings.damping_velocity_max)
        self.resume_gap = float(settings.resume_gap)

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

    def stop(self, t: float) -> None:
        """End any trajectory and command μ = 0 from t: the rate limit brings the joints to
        rest at the acceleration limit, the velocity loop then holds them (a canceled or
        aborted FollowJointTrajectory goal). A later μ or trajectory moves them again."""
        self.executor.cancel()
        self._hold = False
        self.mu = np.zeros(self.n)
        self.ref_watchdog.feed(t)

    def step(self, t: float, dt: float, q, v) -> LoopOutput:
        q = np.asarray(q, dtype=float)
        v = np.asarray(v, dtype=float)
        if dt > self.resume_gap > 0:
            self.resumes += 1
            L = self.limits
            self.shaper.reset(np.clip(v, -L.velocity_max, L.velocity_max))
            self.pi.reset()
            dt = self.resume_dt
        if self.executor.active is not None and self._hold:
            mu_t = self.executor.reference(t, q)
            source = 'trajectory' if self.executor.running(t) else 'hold'
        elif self.ref_watchdog.fresh(t):
            mu_t, source = self.mu, 'reference'
        else:
            mu_t = np.zeros(self.n)
            source = 'stale' if self.ref_watchdog.last is not None else 'none'
        damping = self.damp_watchdog.fresh(t)
        xi = np.clip(self.xi, -self.xi_max, self.xi_max) if damping else np.zeros(self.n)
        v_cmd = self.shaper.shape(mu_t, xi, q, dt)
        ff = self.gravity(q) if self.gravity is not None else None
        tau = self.pi.update(v_cmd, v, dt, ff)
        if not np.all(np.isfinite(tau)):
            self.nonfinite_outputs += 1
            self.pi.reset()
            tau = np.zeros(self.n) if ff is None else np.clip(ff, -self.pi.torque_limit,
                                                               self.pi.torque_limit)
        return LoopOutput(tau, v_cmd, source, damping)
