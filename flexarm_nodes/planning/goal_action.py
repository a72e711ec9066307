"""The planner's MoveToGoal action goals over a :class:`PlannerSession` (ROS-free; the node's
action server in nodes/goal_action_server.py is a thin wrapper).

One action goal is active at a time, and it shares the session with the ``goal`` topic:
the newest goal from either path wins.

- :meth:`ActionGoals.start` hands a goal to the session, which validates it as a topic
  goal (joint count and names, finite, inside x_min ≤ x_f ≤ x_max; an empty one is not a
  goal here). An invalid goal ends at once with ``INVALID_GOAL`` and the one-line reason;
  the planner keeps what it was doing, so nothing moves and an active goal keeps running.
  A valid one preempts the active action goal (``STOPPED``, "preempted by …").
- A goal (or an empty cancel message) on the ``goal`` topic ends the active action goal with
  ``STOPPED`` and says so (:meth:`ActionGoals.check`).
- :meth:`ActionGoals.cancel` (an action cancel request) is the topic path's cancel: the
  session decelerates to rest within a_max; the goal ends ``CANCELED`` once the command is
  zero.
- Every planner tick (:meth:`ActionGoals.after_tick`) ends the active goal with ``SUCCESS``
  when the session reports it reached (‖q − x_f‖_∞ ≤ reach tolerance; the planner keeps
  holding it) and gives its feedback: ‖x_f − q‖₂ [rad], per vibration plane the best joint's
  controllability max_j f_ji of F(q) ([EAMPC] eq. 11) and the solve time [s].
- :meth:`ActionGoals.shutdown`: the node is going away, the active goal ends
  ``PLANNER_FAILED``.
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from enum import IntEnum

import numpy as np

from flexarm_nodes.planning.session import GoalEvent, PlannerSession, Tick

#: a command at rest: every |u_0| at most this [rad/s]
REST_TOLERANCE = 1e-6


class ResultCode(IntEnum):
    """MoveToGoal.Result error codes (interfaces/flexarm_interfaces/action/MoveToGoal.action).
    TIMEOUT is a client's own (mpc_planner never sends it)."""

    SUCCESS = 0
    INVALID_GOAL = 1
    CANCELED = 2
    TIMEOUT = 3
    PLANNER_FAILED = 4
    STOPPED = 5


@dataclass(frozen=True)
class GoalOutcome:
    """How one action goal ended: `status` 'succeeded', 'aborted' or 'canceled'."""

    goal_id: str
    status: str
    code: ResultCode
    message: str

    @property
    def reached(self) -> bool:
        return self.code == ResultCode.SUCCESS


@dataclass(frozen=True)
class GoalFeedback:
    """One feedback sample: distance ‖x_f − q‖₂ [rad], per-plane controllability (0..1),
    solve time [s]."""

    distance: float
    controllability: tuple[float, ...]
    solve_time: float


class ActionGoals:
    """The active action goal of one planner session (module docstring)."""

    def __init__(self, session: PlannerSession) -> None:
        self.session = session
        self.active = ''          # goal id of the active action goal ('' = none)
        self.cancelling = False
        self.last_event: GoalEvent | None = None

    def start(self, goal_id: str, names: Sequence[str],
              positions: Sequence[float]) -> list[GoalOutcome]:
        """Make goal `goal_id` the session's goal (the session's GoalEvent in `last_event`);
        the goals that end with it (itself when invalid, else the preempted one)."""
        if len(positions) == 0 and len(names) == 0:   # the topic's cancel form: not a goal
            event = GoalEvent('rejected', goal_id, 'goal: no joint positions (cancel with '
                              'an action cancel request)')
        else:
            event = self.session.on_goal(list(names), list(positions), goal_id)
        self.last_event = event
        if event.kind != 'accepted':
            return [GoalOutcome(goal_id, 'aborted', ResultCode.INVALID_GOAL, event.reason)]
        out = []
        if self.active and self.active != goal_id:
            out.append(GoalOutcome(self.active, 'aborted', ResultCode.STOPPED,
                                   f'preempted by goal {goal_id}'))
        self.active, self.cancelling = goal_id, False
        return out

    def cancel(self, goal_id: str) -> None:
        """A cancel request for `goal_id`: decelerate to rest (ends at a later tick)."""
        if goal_id != self.active or self.cancelling:
            return
        self.cancelling = True
        self.last_event = self.session.on_goal([], [], f'{goal_id}/cancel')

    def check(self) -> list[GoalOutcome]:
        """The active goal ended by the ``goal`` topic (another goal, or a cancel)."""
        s = self.session
        if not self.active or s.goal_id == self.active:
            return []
        if self.cancelling:
            if s.goal_id == f'{self.active}/cancel':
                return []
            # a new goal while decelerating: this goal's cancel is complete
            return self._end('canceled', ResultCode.CANCELED,
                             f'canceled; goal {s.goal_id} is now active')
        if s.planner.goal is None:
            return self._end('aborted', ResultCode.STOPPED, 'cancelled on the goal topic')
        return self._end('aborted', ResultCode.STOPPED,
                         f'preempted by goal {s.goal_id} on the goal topic')

    def after_tick(self, tick: Tick) -> tuple[list[GoalOutcome], GoalFeedback | None]:
        """After a planner tick: the goals that ended and the active goal's feedback."""
        out = self.check()
        if not self.active:
            return out, None
        res = tick.result
        F = np.asarray(res.controllability, float)
        best = np.clip(F.max(axis=0), 0.0, 1.0) if F.size else ()   # √(·+ε) can pass 1
        feedback = GoalFeedback(float(res.distance), tuple(float(v) for v in best),
                                float(res.solve_time))
        if self.cancelling:
            if np.max(np.abs(tick.u0), initial=0.0) <= REST_TOLERANCE:
                out += self._end('canceled', ResultCode.CANCELED, 'canceled: at rest')
        elif tick.state == 'reached':
            out += self._end('succeeded', ResultCode.SUCCESS,
                             f'reached: distance {res.distance:.4f} rad')
        return out, feedback

    def shutdown(self) -> list[GoalOutcome]:
        """The planner is stopping: the active goal ends PLANNER_FAILED."""
        if not self.active:
            return []
        return self._end('aborted', ResultCode.PLANNER_FAILED, 'mpc_planner shutting down')

    def _end(self, status: str, code: ResultCode, message: str) -> list[GoalOutcome]:
        outcome = GoalOutcome(self.active, status, code, message)
        self.active, self.cancelling = '', False
        return [outcome]
