"""FollowJointTrajectory goals on velocity_controller: validation with result codes, path and
goal tolerances, and the monitor that decides how a goal ends (docs/cascade.md,
FollowJointTrajectory). joint_trajectory_controller's semantics (ros2_controllers), ROS-free:

Validation, before anything moves (the first failing check is the result):

====================  ===================  ==========================================
check                 result code          notes
====================  ===================  ==========================================
multi-DOF joints      INVALID_GOAL (−1)    not supported
joint names           INVALID_JOINTS (−2)  every controller joint exactly once, any order
tolerance joint name  INVALID_JOINTS (−2)  a path/goal tolerance names an unknown joint
no points             INVALID_GOAL (−1)
old header stamp      OLD_HEADER_TIMESTAMP  stamp ≠ 0 and stamp + last time_from_start
                      (−3)                  before now
point sizes           INVALID_GOAL (−1)    positions n; velocities, accelerations 0 or n
                                            (all points or none); no efforts
times                 INVALID_GOAL (−1)    ≥ 0, strictly increasing
finite values         INVALID_GOAL (−1)
tolerance values      INVALID_GOAL (−1)    > 0, 0 (default) or −1 (none); finite
limits, start         INVALID_GOAL (−1)    control/trajectory.py: the interpolated profile
                                            inside position/velocity/acceleration limits,
                                            a first point at t = 0 at the joints
====================  ===================  ==========================================

Tolerances (control_msgs/JointTolerance per joint): 0 keeps the controller's default, −1
removes the tolerance, > 0 sets it. A default of 0 is no tolerance. Acceleration tolerances
are accepted but not checked (joint_states carry no acceleration; joint_trajectory_controller
also checks them only with an acceleration state interface). goal_time_tolerance: 0 keeps
the default, whose 0 means "wait for the goal tolerance indefinitely".

Monitoring, per control step at t (trajectory from t_s to t_e = t_s + duration):

- t_s ≤ t < t_e: |q_d − q| and |q̇_d − q̇| against the path tolerance, a violation aborts
  with PATH_TOLERANCE_VIOLATED (−4);
- t ≥ t_e: every joint within the goal tolerance of the last point (position, velocity)
  succeeds (SUCCESSFUL); still outside it at t > t_e + goal_time_tolerance aborts with
  GOAL_TOLERANCE_VIOLATED (−5).
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from enum import IntEnum

import numpy as np

from flexarm_msgs_py.values import JointTolerance, Trajectory, TrajectoryGoal
from flexarm_nodes.control.errors import GoalRejected
from flexarm_nodes.parameters import param

ERASE = -1.0          # JointTolerance: "no tolerance"
NS_PER_S = 1_000_000_000


class GoalCode(IntEnum):
    """control_msgs/action/FollowJointTrajectory result codes."""

    SUCCESSFUL = 0
    INVALID_GOAL = -1
    INVALID_JOINTS = -2
    OLD_HEADER_TIMESTAMP = -3
    PATH_TOLERANCE_VIOLATED = -4
    GOAL_TOLERANCE_VIOLATED = -5


@dataclass(frozen=True)
class TrajectoryGoalSettings:
    """Default tolerances of FollowJointTrajectory goals (a goal's own override them) and
    the feedback rate."""

    path_position_tolerance: float = field(default=0.0, metadata=param(
        'default path tolerance of |q_d − q| while a goal runs (0 = not checked)', 'rad',
        low=0.0, high=10.0))
    path_velocity_tolerance: float = field(default=0.0, metadata=param(
        'default path tolerance of |q̇_d − q̇| while a goal runs (0 = not checked)', 'rad/s',
        low=0.0, high=100.0))
    goal_position_tolerance: float = field(default=0.02, metadata=param(
        "default goal tolerance of |q_final − q| at the trajectory's end (0 = not checked)",
        'rad', low=0.0, high=10.0))
    goal_velocity_tolerance: float = field(default=0.05, metadata=param(
        "default goal tolerance of |q̇_final − q̇| at the trajectory's end (0 = not checked)",
        'rad/s', low=0.0, high=100.0))
    goal_time_tolerance: float = field(default=1.0, metadata=param(
        "default time after the trajectory's end to reach the goal tolerance before the goal "
        'aborts (0 = wait indefinitely)', 's', low=0.0, high=3600.0))
    feedback_rate: float = field(default=20.0, metadata=param(
        'FollowJointTrajectory feedback rate (controller time)', 'Hz', low=0.1, high=500.0))


@dataclass(frozen=True)
class Tolerances:
    """Per-joint tolerances in controller joint order (inf = not checked) and the goal time
    tolerance [s] (inf = wait indefinitely)."""

    path_position: np.ndarray
    path_velocity: np.ndarray
    goal_position: np.ndarray
    goal_velocity: np.ndarray
    goal_time: float

    @classmethod
    def defaults(cls, n: int, s: TrajectoryGoalSettings) -> Tolerances:
        def full(v: float) -> np.ndarray:
            return np.full(n, _unchecked(v))
        return cls(full(s.path_position_tolerance), full(s.path_velocity_tolerance),
                   full(s.goal_position_tolerance), full(s.goal_velocity_tolerance),
                   _unchecked(s.goal_time_tolerance))


def _unchecked(v: float) -> float:
    """A default tolerance: 0 means not checked (inf)."""
    return math.inf if v <= 0 else float(v)


@dataclass(frozen=True)
class CheckedGoal:
    """A validated goal: the trajectory in controller joint order, its tolerances, and its
    start time [ns] (None = now)."""

    trajectory: Trajectory
    tolerances: Tolerances
    start_ns: int | None


def _reject(code: GoalCode, why: str):
    raise GoalRejected(code, why)


def check_goal(goal: TrajectoryGoal, joint_names: Sequence[str],
               defaults: TrajectoryGoalSettings, now_ns: int) -> CheckedGoal:
    """Validate `goal` against the controller's joints and time `now_ns` (module docstring,
    every check but the limits, which TrajectoryExecutor.load does). Raises GoalRejected
    with the result code and the reason."""
    expected = tuple(joint_names)
    n = len(expected)
    listed = ', '.join(expected)
    if goal.multi_dof_joints:
        _reject(GoalCode.INVALID_GOAL, 'multi_dof_trajectory is not supported (the '
                'controller has single-DOF joints only)')
    names = goal.joint_names
    if not names:
        _reject(GoalCode.INVALID_JOINTS, f'trajectory.joint_names is empty; expected {listed}')
    for k, name in enumerate(names):
        if name not in expected:
            _reject(GoalCode.INVALID_JOINTS, f'joint {name!r} is not a joint of this '
                    f'controller ({listed})')
        if name in names[:k]:
            _reject(GoalCode.INVALID_JOINTS, f'joint {name!r} is named twice')
    missing = [j for j in expected if j not in names]
    if missing:
        _reject(GoalCode.INVALID_JOINTS, 'joints missing: ' + ', '.join(missing)
                + ' (a goal names every joint of the controller)')
    for what, tols in (('path_tolerance', goal.path_tolerance),
                       ('goal_tolerance', goal.goal_tolerance)):
        for tol in tols:
            if tol.name not in expected:
                _reject(GoalCode.INVALID_JOINTS, f'{what} names joint {tol.name!r}, not a '
                        f'joint of this controller ({listed})')
    if not goal.times:
        _reject(GoalCode.INVALID_GOAL, 'trajectory has no points')
    times = np.asarray(goal.times, dtype=float)
    bad_t = np.flatnonzero(~np.isfinite(times) | (times < 0))
    if bad_t.size:
        k = int(bad_t[0])
        _reject(GoalCode.INVALID_GOAL, f'time_from_start of point {k} is {times[k]:.6g} s; '
                'times must be finite and >= 0 s')
    if goal.stamp_ns != 0 and goal.stamp_ns + round(goal.times[-1] * NS_PER_S) < now_ns:
        _reject(GoalCode.OLD_HEADER_TIMESTAMP,
                f'trajectory stamped {goal.stamp_ns / NS_PER_S:.9g} s ends '
                f'{(now_ns - goal.stamp_ns) / NS_PER_S - goal.times[-1]:.3g} s before the '
                f'controller time {now_ns / NS_PER_S:.9g} s (0 = start now)')
    order = [names.index(j) for j in expected]
    arrays = {}
    for what, rows, required in (('positions', goal.positions, True),
                                 ('velocities', goal.velocities, False),
                                 ('accelerations', goal.accelerations, False)):
        sizes = {len(r) for r in rows}
        if not required and sizes == {0}:
            arrays[what] = None
            continue
        for k, r in enumerate(rows):
            if len(r) != n:
                extra = '' if required else ' (or none, in every point)'
                _reject(GoalCode.INVALID_GOAL, f'point {k}: {len(r)} {what} for {n} joints'
                        + extra)
        a = np.asarray(rows, dtype=float)[:, order]
        bad = np.argwhere(~np.isfinite(a))
        if bad.size:
            k, j = bad[0]
            _reject(GoalCode.INVALID_GOAL, f'point {k}: {what} of joint {expected[j]} is '
                    f'{a[k, j]}, not finite')
        arrays[what] = a
    if any(len(r) for r in goal.efforts):
        _reject(GoalCode.INVALID_GOAL, 'efforts in trajectory points are not supported '
                '(velocity_controller follows positions and velocities)')
    if arrays['accelerations'] is not None and arrays['velocities'] is None:
        _reject(GoalCode.INVALID_GOAL, 'accelerations given without velocities')
    steps = np.diff(times)
    if np.any(~(steps > 0)):
        k = int(np.flatnonzero(~(steps > 0))[0]) + 1
        _reject(GoalCode.INVALID_GOAL, f'time_from_start of point {k} ({times[k]:.6g} s) is '
                f'not after point {k - 1} ({times[k - 1]:.6g} s); times must increase '
                'strictly')
    tolerances = _tolerances(goal, expected, defaults)
    start_ns = goal.stamp_ns if goal.stamp_ns > now_ns else None
    traj = Trajectory(expected, times, arrays['positions'], arrays['velocities'],
                      arrays['accelerations'])
    return CheckedGoal(traj, tolerances, start_ns)


def resolve_tolerance(default: float, value: float, what: str) -> float:
    """One JointTolerance entry over its default (inf = not checked): 0 keeps the default,
    −1 removes the tolerance, > 0 sets it; anything else is a GoalRejected(INVALID_GOAL)."""
    if not math.isfinite(value) or (value < 0 and value != ERASE):
        _reject(GoalCode.INVALID_GOAL, f'{what} = {value:g} is not a tolerance (> 0, 0 = the '
                'default, -1 = none)')
    if value == ERASE:
        return math.inf
    return float(value) if value > 0 else default


def _tolerances(goal: TrajectoryGoal, expected: tuple[str, ...],
                defaults: TrajectoryGoalSettings) -> Tolerances:
    base = Tolerances.defaults(len(expected), defaults)
    out = {k: getattr(base, k).copy() for k in ('path_position', 'path_velocity',
                                                 'goal_position', 'goal_velocity')}

    def apply(kind: str, tols: tuple[JointTolerance, ...]) -> None:
        for tol in tols:
            j = expected.index(tol.name)
            for part in ('position', 'velocity', 'acceleration'):
                what = f'{kind}_tolerance of joint {tol.name}: {part}'
                value = getattr(tol, part)
                if part == 'acceleration':      # accepted, not checked (module docstring)
                    resolve_tolerance(math.inf, value, what)
                    continue
                arr = out[f'{kind}_{part}']
                arr[j] = resolve_tolerance(arr[j], value, what)
    apply('path', goal.path_tolerance)
    apply('goal', goal.goal_tolerance)
    gt = goal.goal_time_tolerance
    if not math.isfinite(gt) or gt < 0:
        _reject(GoalCode.INVALID_GOAL, f'goal_time_tolerance = {gt:g} s must be >= 0 s '
                '(0 = the default)')
    goal_time = float(gt) if gt > 0 else base.goal_time
    return Tolerances(out['path_position'], out['path_velocity'], out['goal_position'],
                      out['goal_velocity'], goal_time)


@dataclass(frozen=True)
class Outcome:
    """How a goal ended: status 'succeeded', 'aborted' or 'canceled', its result code and
    error string."""

    status: str
    code: GoalCode
    message: str


def aborted(code: GoalCode, message: str) -> Outcome:
    return Outcome('aborted', code, message)


def canceled(message: str) -> Outcome:
    return Outcome('canceled', GoalCode.SUCCESSFUL, message)


class GoalMonitor:
    """Watches one running goal (module docstring, Monitoring). `update` once per control
    step; `feedback_due` says when to publish feedback (every `feedback_period` of
    controller time, and at the first step)."""

    def __init__(self, joint_names: Sequence[str], tolerances: Tolerances, t_start: float,
                 duration: float, final_position, final_velocity=None,
                 feedback_period: float = 0.05) -> None:
        self.joint_names = tuple(joint_names)
        self.tol = tolerances
        self.t_start = float(t_start)
        self.t_end = float(t_start + duration)
        n = len(self.joint_names)
        self.final_q = np.asarray(final_position, dtype=float)
        self.final_v = np.zeros(n) if final_velocity is None else \
            np.asarray(final_velocity, dtype=float)
        self.feedback_period = float(feedback_period)
        self._next_feedback: float | None = None
        # while the trajectory runs (500 Hz): nothing to compute when no path tolerance is set
        self._path_checked = bool(np.isfinite(tolerances.path_position).any()
                                  or np.isfinite(tolerances.path_velocity).any())

    def feedback_due(self, t: float) -> bool:
        if self._next_feedback is not None and t < self._next_feedback:
            return False
        self._next_feedback = t + self.feedback_period
        return True

    def update(self, t: float, q_desired, v_desired, q, v) -> Outcome | None:
        """The goal's outcome at step t (None while it runs)."""
        q = np.asarray(q, dtype=float)
        v = np.asarray(v, dtype=float)
        if t < self.t_start:
            return None
        if t < self.t_end:
            if not self._path_checked:
                return None
            why = self._violation(np.asarray(q_desired) - q, np.asarray(v_desired) - v,
                                  self.tol.path_position, self.tol.path_velocity)
            if why:
                return aborted(GoalCode.PATH_TOLERANCE_VIOLATED,
                               f'path tolerance violated at t = {t - self.t_start:.3f} s of '
                               f'the trajectory: {why}')
            return None
        why = self._violation(self.final_q - q, self.final_v - v, self.tol.goal_position,
                              self.tol.goal_velocity)
        if not why:
            return Outcome('succeeded', GoalCode.SUCCESSFUL, '')
        late = t - self.t_end
        if late > self.tol.goal_time:
            return aborted(GoalCode.GOAL_TOLERANCE_VIOLATED,
                           f'goal tolerance not reached {late:.3f} s after the trajectory\'s '
                           f'end (goal_time_tolerance {self.tol.goal_time:g} s): {why}')
        return None

    def _violation(self, e_q, e_v, tol_q, tol_v) -> str:
        for what, err, tol, unit in (('position', e_q, tol_q, 'rad'),
                                     ('velocity', e_v, tol_v, 'rad/s')):
            over = np.abs(err) > tol
            if np.any(over):
                j = int(np.flatnonzero(over)[0])
                return (f'joint {self.joint_names[j]} {what} error {err[j]:.4g} {unit} '
                        f'exceeds {tol[j]:g} {unit}')
        return ''
