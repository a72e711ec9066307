"""Following one goal from the planner's ``status`` (ROS-free; used by ``flexarm goal``).

The planner reports per solve ``state``, ``goal_id``, ``instance``, ``distance``, ``f11`` and
``command``, and per goal message an ``event`` (accepted / rejected / cancelled) with the goal
id. A planner that restarts loses its goal: its status then comes from a new ``instance``
with no goal id, and :class:`GoalProgress` goes back to 'pending' so the sender resends the
same goal (it keeps its id), which the new planner accepts and plans to from the measured
state. A new instance already following another goal id preempts this one. Residual
strain is the largest deviation of any gauge from its slow running mean (a first-order
low-pass with time constant ``tau``), i.e. the ringing on top of the static offsets.
"""
from __future__ import annotations

from collections.abc import Mapping

import numpy as np


class ResidualStrain:
    """max_i |δ_i − δ̄_i| with δ̄ ← δ̄ + (Δt/τ)(δ − δ̄) [µε]."""

    def __init__(self, tau: float = 2.0) -> None:
        self.tau = tau
        self.mean: np.ndarray | None = None
        self.t: float | None = None
        self.value = float('nan')

    def update(self, t: float, strain) -> float:
        d = np.asarray(strain, float)
        if self.mean is None or self.mean.shape != d.shape or self.t is None:
            self.mean = d.copy()
        else:
            a = min(1.0, max(0.0, t - self.t) / self.tau)
            self.mean += a * (d - self.mean)
        self.t = t
        self.value = float(np.max(np.abs(d - self.mean))) if d.size else float('nan')
        return self.value


class GoalProgress:
    """Outcome of one goal: 'pending' (not yet acknowledged, or lost by a restarted
    planner: resend), 'accepted', 'reached', 'rejected', 'preempted', 'stopped' (cancel:
    command at rest). `restarts` counts the planner restarts seen while the goal was active."""

    def __init__(self, goal_id: str, cancel: bool = False) -> None:
        self.goal_id = goal_id
        self.cancel = cancel
        self.outcome = 'pending'
        self.reason = ''
        self.latest: dict[str, str] = {}
        self.instance = ''      # the planner instance that acknowledged the goal
        self.restarts = 0
        self._known: frozenset = frozenset()   # instances seen before an action's response

    @property
    def done(self) -> bool:
        return self.outcome in ('reached', 'rejected', 'preempted', 'stopped')

    def server_accepted(self, known_instances=frozenset()) -> None:
        """The planner accepted the goal through its action. Its status may not have named
        the accepting instance yet: the planner instances seen on status before the response
        (`known_instances`) are taken for it; a status from another instance without any goal
        is a restarted planner (with none seen, the first instance to speak is taken)."""
        if self.outcome == 'pending':
            self.outcome = 'accepted'
        self._known = frozenset(known_instances)

    def on_status(self, values: Mapping[str, str], message: str = '') -> None:
        """Feed one mpc_planner status entry."""
        gid = values.get('goal_id', '')
        instance = values.get('instance', '')
        event = values.get('event')
        if event is not None:
            if gid == self.goal_id:
                if event == 'rejected':
                    self.outcome, self.reason = 'rejected', values.get('reason', message)
                elif self.outcome == 'pending':
                    self.outcome = 'accepted'
                    self.instance = instance
            elif self.outcome == 'accepted' and event in ('accepted', 'cancelled'):
                self.outcome, self.reason = 'preempted', f'preempted by {gid}'
            return
        self.latest = dict(values)
        if self.outcome == 'accepted' and instance and not self.instance:
            known = self._known
            if gid == self.goal_id or instance in known or not known:
                self.instance = instance        # the planner that accepted the goal
            elif not gid and values.get('state') == 'idle':
                # a planner not seen before, without any goal: the one that accepted died
                # before its status named it, and this one lost the goal: resend
                self.outcome = 'pending'
                self.restarts += 1
                return
        if self.outcome == 'accepted' and instance and self.instance and \
                instance != self.instance and gid != self.goal_id:
            if gid:
                self.outcome = 'preempted'
                self.reason = f'preempted by {gid} (planner restarted)'
            else:
                self.outcome = 'pending'    # a restarted planner without a goal: resend
                self.restarts += 1
            return
        if self.outcome in ('pending', 'accepted') and gid == self.goal_id:
            if self.outcome == 'pending':
                self.outcome, self.instance = 'accepted', instance
            if self.cancel:
                if values.get('state') == 'idle' and _at_rest(values.get('command', '')):
                    self.outcome = 'stopped'
            elif values.get('state') == 'reached':
                self.outcome = 'reached'

    def line(self, t: float, residual: float) -> str:
        v = self.latest
        strain = 'n/a' if not np.isfinite(residual) else f'{residual:.1f} µε'
        return (f't={t:5.1f}s  state {v.get("state", "?"):8s} distance '
                f'{v.get("distance", "?")} rad  f11 {v.get("f11", "?")}  residual strain '
                f'{strain}')


def _at_rest(command: str, tol: float = 1e-6) -> bool:
    try:
        values = [float(x) for x in command.split()]
    except ValueError:
        return False
    return bool(values) and max(abs(x) for x in values) <= tol
