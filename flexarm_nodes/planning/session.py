"""Goal handling around the MPC for one arm (ROS-free; the planner node is a thin wrapper).

States: ``idle`` (no goal; the command decelerates to rest within a_max), ``moving``,
``reached`` (‖q − x_f‖_∞ ≤ reach tolerance; the MPC keeps holding the goal), ``rejected``
(the last goal was invalid and none is active: nothing moves).

Goal messages (``goal`` topic, sensor_msgs/JointState):
- positions in joint order, or with names in any order (unknown names are rejected);
- **an empty position list cancels** the active goal: the planner decelerates to rest;
- a new valid goal preempts the active one (the warm start is kept);
- an invalid goal is rejected with a one-line reason and changes nothing (an active goal
  keeps running; at rest the arm stays at rest);
- the active goal again under its own goal id (header.frame_id; a sender resending until it
  hears the acceptance) is acknowledged again and changes nothing.

Solves whose wall time exceeds ``deadline`` (0 = never; the node uses Δt in realtime mode)
and failed solves are replaced by the planner's safe command and counted.

Commanding (``Tick.publish``): with ``quiet_until_goal`` (the node's timer mode) nothing is
commanded until the first goal is accepted: a velocity controller that never had a
reference holds μ = 0 on its own, one still running a previous planner's μ keeps it until
its reference timeout, and other command sources (a trajectory and its final-position hold)
are not overridden. The first commanded tick takes u_{−1} from the measured joint velocity
(:meth:`MpcPlanner.step`), so a planner (re)started on a moving arm continues the motion it
finds within a_max. From then on every tick commands, a cancelled goal decelerating within
a_max and then holding zero. Without ``quiet_until_goal`` (the default; lockstep, where
the velocity controller waits for a reference at every planner tick) idle ticks command the
deceleration from the measured velocity, i.e. zero for an arm at rest.

``instance`` identifies this session on ``status``: a client following a goal sees a
restarted planner as a new instance without a goal and resends its goal
(:class:`flexarm_nodes.planning.progress.GoalProgress`).
"""
from __future__ import annotations

import uuid
from collections.abc import Sequence
from dataclasses import dataclass, field, fields

import numpy as np

from flexarm_nodes.planning.errors import GoalRejected, PlanningConfigError
from flexarm_nodes.planning.goal import order_goal, validate_goal
from flexarm_nodes.planning.mpc import MpcPlanner, MpcResult
from flexarm_nodes.planning.settings import MpcSettings

#: GoalEvent.reason of a sender's resend of the active goal (acknowledged, nothing restarts)
REPEAT = 'repeat of the active goal'


@dataclass(frozen=True)
class GoalEvent:
    """Outcome of a goal message: kind 'accepted', 'cancelled' or 'rejected'."""

    kind: str
    goal_id: str
    reason: str = ''
    goal: tuple[float, ...] = ()


@dataclass
class Tick:
    """One planner period: the command to send (only if `publish`) and what to report."""

    u0: np.ndarray
    result: MpcResult
    state: str
    values: dict[str, str] = field(default_factory=dict)
    warn: str = ''
    publish: bool = True


class PlannerSession:
    """Goal state machine + MPC for one arm (see module docstring)."""

    def __init__(self, planner: MpcPlanner, joint_names: Sequence[str],
                 reach_tolerance: float = 0.01, deadline: float = 0.0, *,
                 quiet_until_goal: bool = False, instance: str = '') -> None:
        self.planner = planner
        self.joint_names = tuple(joint_names)
        self.reach_tolerance = float(reach_tolerance)
        self.deadline = float(deadline)
        self.quiet_until_goal = bool(quiet_until_goal)
        self.instance = instance or uuid.uuid4().hex[:12]
        self.commanding = not self.quiet_until_goal
        self.goal_id = ''
        self.state = 'idle'
        self.counts = {'solves': 0, 'fallbacks': 0, 'overruns': 0, 'rejected': 0,
                       'accepted': 0, 'cancelled': 0, 'ignored_joint_states': 0,
                       'nonfinite_commands': 0}
        self.last_reason = ''
        self._serial = 0

    def apply(self, settings: MpcSettings, reach_tolerance: float, deadline: float) -> None:
        """Take changed settings between ticks: β (an NLP parameter, no rebuild), the reach
        tolerance and the deadline. Any other MpcSettings change would need a new planner:
        PlanningConfigError naming it, and nothing changes."""
        old = self.planner.settings
        other = [f.name for f in fields(MpcSettings)
                 if f.name != 'beta' and getattr(settings, f.name) != getattr(old, f.name)]
        if other:
            raise PlanningConfigError(f'{", ".join(other)}: cannot change while planning')
        if settings.beta != self.planner.beta:
            self.planner.set_beta(settings.beta)
        self.reach_tolerance = float(reach_tolerance)
        self.deadline = float(deadline)

    # ------------------------------------------------------------------ goals
    def on_goal(self, names: Sequence[str], positions: Sequence[float],
                goal_id: str = '') -> GoalEvent:
        """Handle a goal message (see module docstring). Never raises for bad input."""
        self._serial += 1
        gid = goal_id or f'goal-{self._serial}'
        if len(positions) == 0 and len(names) == 0:
            self.planner.clear_goal()
            self.counts['cancelled'] += 1
            self.goal_id = gid
            self.state = 'idle'
            return GoalEvent('cancelled', gid, 'cancelled: decelerating to rest')
        try:
            x = order_goal(list(names), list(positions), self.joint_names)
            x = validate_goal(x, self.planner.settings, self.joint_names)
        except GoalRejected as err:
            self.counts['rejected'] += 1
            self.last_reason = str(err)
            if self.planner.goal is None:
                self.state = 'rejected'
            return GoalEvent('rejected', gid, str(err))
        goal = tuple(float(v) for v in x)
        if goal_id and gid == self.goal_id and self.planner.goal is not None and \
                goal == tuple(float(v) for v in self.planner.goal):
            # a sender's resend of the active goal (it had not heard the acceptance yet):
            # acknowledged again, nothing restarts
            return GoalEvent('accepted', gid, REPEAT, goal)
        self.planner.set_goal(x)
        self.goal_id = gid
        self.state = 'moving'
        self.counts['accepted'] += 1
        return GoalEvent('accepted', gid, '', goal)

    # ------------------------------------------------------------------ periods
    def ignore_sample(self) -> None:
        """Count a joint_states sample that was not used (non-finite or malformed)."""
        self.counts['ignored_joint_states'] += 1

    def tick(self, q, velocity=None) -> Tick:
        """Plan from the measured q (and joint velocity [rad/s], used only by the first
        commanded tick); returns the (always finite, bounded) command and whether to send
        it (module docstring)."""
        if not self.commanding and self.planner.goal is None:
            res = self.planner.observe(q)
            return Tick(res.u0, res, self.state, self._values(res), '', publish=False)
        self.commanding = True
        res = self.planner.step(q, self.deadline, velocity=velocity)
        self.counts['solves'] += 1
        warn = ''
        if res.status == 'overrun':
            self.counts['overruns'] += 1
            warn = f'solve overran its period ({res.solve_time * 1e3:.1f} ms): safe command'
        elif res.safe:
            self.counts['fallbacks'] += 1
            warn = f'solver failed ({res.message}): safe command'
        goal = self.planner.goal
        if goal is not None:
            dist = float(np.max(np.abs(np.asarray(q, float) - goal)))
            self.state = 'reached' if dist <= self.reach_tolerance else 'moving'
        elif self.state not in ('rejected',):
            self.state = 'idle'
        u0 = self._finite(res)
        return Tick(u0, res, self.state, self._values(res), warn)

    def stale(self, q) -> Tick:
        """The joint state is too old to plan from: the planner's safe command (nothing
        before the first commanded tick)."""
        if not self.commanding:
            res = self.planner.observe(q)
            return Tick(res.u0, res, self.state, self._values(res), '', publish=False)
        res = self.planner.fallback(q, 'stale joint_states')
        return Tick(self._finite(res), res, self.state, self._values(res),
                    'stale joint_states: decelerating')

    def _finite(self, res: MpcResult) -> np.ndarray:
        """res.u0, with any non-finite entry (never expected: the planner already guards its
        paths) replaced by 0 and counted; a non-finite plan becomes x_0 held at rest."""
        u0 = np.asarray(res.u0, float)
        if not np.all(np.isfinite(u0)):
            self.counts['nonfinite_commands'] += 1
            u0 = np.where(np.isfinite(u0), u0, 0.0)
            res.u0 = u0
        if not (np.all(np.isfinite(res.x)) and np.all(np.isfinite(res.u))):
            self.counts['nonfinite_commands'] += 1
            x0 = np.where(np.isfinite(res.x[0]), res.x[0], 0.0)
            res.x = np.repeat(x0[None, :], res.x.shape[0], axis=0)
            res.u = np.zeros_like(res.u)
        return u0

    def _values(self, res: MpcResult) -> dict[str, str]:
        F = res.controllability
        f11 = float(F[0, 0]) if F.size else float('nan')
        goal = self.planner.goal
        values = {
            'state': self.state,
            'goal_id': self.goal_id,
            'instance': self.instance,
            'goal': '' if goal is None else ' '.join(f'{v:.6g}' for v in goal),
            'solve_time_ms': f'{res.solve_time * 1e3:.3f}',
            'iterations': str(res.iterations),
            'cost': f'{res.cost:.6g}',
            'solver_status': res.status,
            'f11': f'{f11:.4f}',
            'c_C': f'{res.c_C:.4f}',
            'distance': f'{res.distance:.5f}',
            'beta': f'{self.planner.beta:g}',
            'command': ' '.join(f'{v:.5g}' for v in res.u0),
            'last_rejection': self.last_reason,
        }
        values.update({k: str(v) for k, v in self.counts.items()})
        return values
