"""velocity_controller's `follow_joint_trajectory` action server
(control_msgs/action/FollowJointTrajectory, docs/cascade.md#followjointtrajectory).

Thin: the goal is read by flexarm_msgs_py, validated by control/trajectory_goal.py and
control/trajectory.py (the `trajectory_command` topic's path: the same executor runs it),
and watched by a GoalMonitor on every control step. Every callback returns at once, so the
500 Hz loop never waits: the goal callback accepts (an invalid goal is accepted and ended at
once as ABORTED with its result code and error string, so the client gets both; nothing
moves), the execute callback is a coroutine that validates, starts the trajectory and awaits
a future the control step completes, and the cancel callback ends the goal itself. Works
under any rclpy executor as long as the server's callbacks are in the control loop's
callback group (default: the node's default group, as the subscriptions).

joint_trajectory_controller's semantics: a new valid goal ends the running one (ABORTED,
INVALID_GOAL, as on Jazzy); cancel ends it CANCELED; on cancel or abort the arm decelerates
to rest within its acceleration limit and is held there (VelocityController.stop); after
SUCCEEDED the last point is held. A trajectory_command message ends a running goal the same
way as a new goal.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from flexarm_msgs_py.convert import NS_PER_S
from flexarm_msgs_py.follow_joint_trajectory import (
    make_trajectory_feedback,
    make_trajectory_result,
    read_trajectory_goal,
)
from flexarm_msgs_py.topics import action
from flexarm_nodes.control.errors import GoalRejected, TrajectoryRejected
from flexarm_nodes.control.trajectory_goal import (
    GoalCode,
    GoalMonitor,
    Outcome,
    TrajectoryGoalSettings,
    aborted,
    canceled,
    check_goal,
)


@dataclass
class _Running:
    handle: object
    monitor: GoalMonitor
    trajectory: object          # the executor's ActiveTrajectory this goal started
    accelerations: tuple        # q̈_d splines, for feedback
    done: object                # rclpy Future completed with the Outcome


class FollowTrajectoryServer:
    """The action server of a velocity_controller node `node` (module docstring)."""

    def __init__(self, node, settings: TrajectoryGoalSettings, callback_group=None) -> None:
        """`callback_group`: the group of the node's control-loop callbacks (None = the
        node's default group, which its subscriptions use): the server's callbacks touch the
        controller, so they must never run concurrently with a control step."""
        from rclpy.action import ActionServer, GoalResponse

        self.node = node
        self.settings = settings
        self.active: _Running | None = None
        self.counts = {'succeeded': 0, 'aborted': 0, 'canceled': 0}
        self.last_outcome = ''
        spec = action('follow_joint_trajectory')
        self.server = ActionServer(node, spec.action_class(), spec.name,
                                   execute_callback=self._execute,
                                   goal_callback=lambda _goal: GoalResponse.ACCEPT,
                                   cancel_callback=self._cancel,
                                   callback_group=callback_group)

    # ------------------------------------------------------------ callbacks
    async def _execute(self, handle):
        outcome = self._start(handle)
        if outcome is None:
            outcome = await self.active.done      # completed by a control step or cancel
        return self._finish_handle(handle, outcome)

    def _cancel(self, handle):
        from rclpy.action import CancelResponse

        run = self.active
        if run is not None and run.handle is handle:
            self.node.ctl.stop(self.node.now_ns / NS_PER_S)
            self._end(canceled('canceled: the arm decelerates to rest and is held there'))
        return CancelResponse.ACCEPT

    # ------------------------------------------------------------ goal life
    def _start(self, handle) -> Outcome | None:
        """Validate and start the goal; an Outcome if it ends at once (nothing moved)."""
        node = self.node
        if handle.is_cancel_requested:
            return canceled('canceled before it started')
        if node.prev_ns is None:
            return aborted(GoalCode.INVALID_GOAL, 'no joint_states received yet: the '
                           'controller does not know where the joints are')
        now = node.now_ns / NS_PER_S
        try:
            goal = check_goal(read_trajectory_goal(handle.request), node.names,
                              self.settings, node.now_ns)
            t0 = None if goal.start_ns is None else goal.start_ns / NS_PER_S
            traj = node.ctl.load_trajectory(goal.trajectory, now, node.q_now, t0)
        except GoalRejected as err:
            return self._rejected(err.code, err)
        except TrajectoryRejected as err:
            return self._rejected(GoalCode.INVALID_GOAL, err)
        if self.active is not None:
            self._end(aborted(GoalCode.INVALID_GOAL, 'preempted by a new goal'))
        v = goal.trajectory.velocities
        monitor = GoalMonitor(node.names, goal.tolerances, traj.t_start, traj.duration,
                              traj.final, None if v is None else v[-1],
                              1.0 / self.settings.feedback_rate)
        from rclpy.task import Future

        self.active = _Running(handle, monitor, traj,
                               tuple(s.derivative(2) for s in traj.splines), Future())
        text = (f'goal accepted: {len(goal.trajectory.times)} points, '
                f'{traj.duration:.3g} s')
        node.get_logger().info(text)
        node.events.append(text)
        return None

    def _rejected(self, code: GoalCode, err: Exception) -> Outcome:
        text = f'goal rejected ({GoalCode(code).name}): {err}'
        self.node.get_logger().error(text)
        self.node.events.append(text)
        return aborted(GoalCode(code), str(err))

    def _end(self, outcome: Outcome) -> None:
        run, self.active = self.active, None
        if run is not None and not run.done.done():
            run.done.set_result(outcome)

    def _finish_handle(self, handle, outcome: Outcome):
        getattr(handle, {'succeeded': 'succeed', 'aborted': 'abort',
                         'canceled': 'canceled'}[outcome.status])()
        self.counts[outcome.status] += 1
        self.last_outcome = f'{outcome.status} ({outcome.code.name})' + (
            f': {outcome.message}' if outcome.message else '')
        if outcome.status != 'succeeded':
            self.node.get_logger().info(f'goal {self.last_outcome}')
        return make_trajectory_result(int(outcome.code), outcome.message)

    # ------------------------------------------------------------ from the node
    def on_step(self, stamp_ns: int, q, v) -> None:
        """After each control step at `stamp_ns` with the measured q, q̇."""
        run = self.active
        if run is None:
            return
        ctl, t = self.node.ctl, stamp_ns / NS_PER_S
        qd, vd = ctl.executor.desired(t)
        outcome = run.monitor.update(t, qd, vd, q, v)
        if run.monitor.feedback_due(t):
            tau = min(max(t - run.trajectory.t_start, 0.0), run.trajectory.duration)
            ad = np.array([float(s(tau)) for s in run.accelerations]) \
                if t < run.monitor.t_end else np.zeros(len(qd))
            run.handle.publish_feedback(make_trajectory_feedback(
                self.node.names, stamp_ns, t - run.trajectory.t_start, (qd, vd, ad), (q, v)))
        if outcome is not None:
            if outcome.status == 'aborted':
                ctl.stop(t)
            self._end(outcome)

    def replaced(self, by: str) -> None:
        """Another command (`by`) replaced the goal's trajectory: the goal ends ABORTED."""
        if self.active is not None:
            self._end(aborted(GoalCode.INVALID_GOAL, f'replaced by {by}'))

    def abort(self, reason: str) -> None:
        """End a running goal ABORTED (INVALID_GOAL) with `reason`; the arm stops."""
        if self.active is not None:
            self.node.ctl.stop(self.node.now_ns / NS_PER_S)
            self._end(aborted(GoalCode.INVALID_GOAL, reason))

    def status_values(self) -> dict:
        vals = {f'goals_{k}': n for k, n in self.counts.items()}
        vals['goal_active'] = int(self.active is not None)
        if self.last_outcome:
            vals['last_goal'] = self.last_outcome
        return vals

    def close(self) -> None:
        self._end(aborted(GoalCode.INVALID_GOAL, 'velocity_controller is shutting down'))
        self.server.destroy()
