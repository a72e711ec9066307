"""mpc_planner's MoveToGoal action server: a thin rclpy wrapper around
:class:`flexarm_nodes.planning.goal_action.ActionGoals` (its docstring has the behaviour).

Never blocks the node's executor: every accepted goal's execute callback is a coroutine that
awaits an rclpy Future, which the planner's own tick (timer or lockstep trigger) resolves
when the goal ends; feedback is published from the tick, at most once per
``feedback_period`` of wall time. Every goal and cancel is reported on ``status`` like a
topic goal (`on_event`, the node's report). An invalid goal is accepted and ends at once with an
ABORTED result (error_code INVALID_GOAL and the one-line reason): a rejected
GoalResponse would carry no reason to the client.
"""
from __future__ import annotations

import time
from collections.abc import Callable

from flexarm_msgs_py.topics import action
from flexarm_nodes.planning.goal_action import ActionGoals, GoalFeedback, GoalOutcome, ResultCode
from flexarm_nodes.planning.session import GoalEvent


class GoalActionServer:
    """The ``move_to_goal`` action of one planner node."""

    def __init__(self, node, goals: ActionGoals, feedback_period: float,
                 on_event: Callable[[GoalEvent], None]) -> None:
        from rclpy.action import ActionServer, CancelResponse, GoalResponse

        spec = action('move_to_goal')
        self._node, self._goals, self._on_event = node, goals, on_event
        self._cls = spec.action_class()
        self._feedback_period = float(feedback_period)
        self._feedback_at = 0.0
        self._handles: dict[str, tuple] = {}      # goal id -> (goal handle, Future)
        self._accept, self._cancel_ok = GoalResponse.ACCEPT, CancelResponse.ACCEPT
        self._reject_cancel = CancelResponse.REJECT
        self._server = ActionServer(
            node, self._cls, spec.name, execute_callback=self._execute,
            goal_callback=lambda request: self._accept,
            handle_accepted_callback=self._on_accepted,
            cancel_callback=self._on_cancel)

    # ------------------------------------------------------------ action callbacks
    def _on_accepted(self, handle) -> None:
        from rclpy.task import Future

        gid = bytes(handle.goal_id.uuid).hex()
        self._handles[gid] = (handle, Future())
        req = handle.request
        names, positions = list(req.joint_names), list(req.positions)
        outcomes = self._goals.start(gid, names, positions)
        self._on_event(self._goals.last_event)      # on status, as a topic goal's
        self._end(outcomes)
        handle.execute()

    def _on_cancel(self, handle):
        gid = bytes(handle.goal_id.uuid).hex()
        if gid != self._goals.active:
            return self._reject_cancel
        self._goals.cancel(gid)
        self._on_event(self._goals.last_event)
        return self._cancel_ok

    async def _execute(self, handle):
        gid = bytes(handle.goal_id.uuid).hex()
        entry = self._handles.get(gid)
        if entry is None:          # not expected: every accepted goal is registered
            handle.abort()
            return self._cls.Result(reached=False, error_code=int(ResultCode.PLANNER_FAILED),
                                    message='unknown goal')
        outcome: GoalOutcome = await entry[1]
        self._handles.pop(gid, None)
        {'succeeded': handle.succeed, 'canceled': handle.canceled}.get(
            outcome.status, handle.abort)()
        return self._cls.Result(reached=outcome.reached, error_code=int(outcome.code),
                                message=outcome.message)

    # ------------------------------------------------------------ from the planner node
    def check(self) -> None:
        """After a goal-topic message: end the action goal it replaced."""
        self._end(self._goals.check())

    def after_tick(self, tick) -> None:
        """After every planner tick: end finished goals, send feedback (rate-limited)."""
        outcomes, feedback = self._goals.after_tick(tick)
        if feedback is not None:
            self._feedback(feedback)
        self._end(outcomes)

    def close(self) -> None:
        self._end(self._goals.shutdown())
        self._server.destroy()

    def _feedback(self, fb: GoalFeedback) -> None:
        now = time.monotonic()
        entry = self._handles.get(self._goals.active)
        if entry is None or now - self._feedback_at < self._feedback_period:
            return
        self._feedback_at = now
        entry[0].publish_feedback(self._cls.Feedback(
            distance_to_goal=fb.distance, controllability=list(fb.controllability),
            solve_time=fb.solve_time))

    def _end(self, outcomes: list[GoalOutcome]) -> None:
        log = self._node.get_logger()
        for outcome in outcomes:
            entry = self._handles.get(outcome.goal_id)
            text = f'action goal {outcome.goal_id[:8]} {outcome.status}: {outcome.message}'
            # one call site per severity: rclpy refuses a severity change at a call site
            if outcome.status == 'aborted':
                log.warning(text)
            else:
                log.info(text)
            if entry is not None and not entry[1].done():
                entry[1].set_result(outcome)
