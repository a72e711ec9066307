"""mpc_planner node: [EAMPC]'s elasticity-aware MPC as the outer cascade.

Thin wrapper around :class:`flexarm_nodes.planning.session.PlannerSession`
(docs/architecture.md, Algorithms):
- subscribes ``joint_states`` (kept serialized, decoded only when a plan reads it) and
  ``goal``; publishes ``velocity_reference`` (μ = u_0, stamped with the joint_states stamp it
  was planned from), ``planned_trajectory`` (x_0..x_K, u_k; only while it has a subscriber) and
  ``status`` after every solve (state, goal id, solve time, iterations, cost, f11, distance…);
- timing: every ``dt`` on the node clock (sim time under ``use_sim_time``); with
  ``lockstep: true`` instead triggered by joint_states whose stamp is a multiple of dt (within
  ``tick_tolerance``), as plant_sim's lockstep protocol expects (Timing and lockstep protocol);
- goals: JointState positions (names optional); an **empty** goal message cancels (smooth
  stop); invalid goals are rejected with a one-line reason on ``status`` and in the log, and
  nothing moves; a new goal preempts the old one;
- the ``move_to_goal`` action (flexarm_interfaces/MoveToGoal, nodes/goal_action_server.py)
  drives the same session: feedback (distance, controllability, solve time) every
  ``feedback_period``, a result per goal; the newest goal from the action or the topic wins;
- commanding: in timer mode no ``velocity_reference`` until the first goal (``status`` is
  published all the same); the first command continues from the measured joint velocity
  (see :mod:`flexarm_nodes.planning.session`); in lockstep every tick is answered;
- joint_states with a non-finite or missing position/velocity are ignored and counted
  (``ignored_joint_states`` on ``status``: the samples a plan read, i.e. every tick-stamped
  one in lockstep, the latest at each timer tick otherwise); an empty velocity field counts
  as unknown.
"""
from __future__ import annotations

import sys
import time
from dataclasses import dataclass, field

import numpy as np

from flexarm_msgs_py.convert import (
    NS_PER_S,
    make_joint_state,
    make_joint_trajectory,
    read_joint_field,
    stamp_to_ns,
)
from flexarm_msgs_py.errors import ContractError
from flexarm_msgs_py.values import Level, Trajectory
from flexarm_nodes.errors import ConfigError
from flexarm_nodes.nodes.base import FlexarmNode, LockstepSettings, NodeSettings, RobotSettings
from flexarm_nodes.nodes.goal_action_server import GoalActionServer
from flexarm_nodes.nodes.streams import subscribe_latest
from flexarm_nodes.parameters import param
from flexarm_nodes.planning.goal_action import ActionGoals
from flexarm_nodes.planning.session import REPEAT
from flexarm_nodes.planning.settings import MpcSettings
from flexarm_nodes.runtime.node_main import run_node

STALE_STATUS_S = 0.5     # status interval while joint_states is stale [s]

@dataclass(frozen=True)
class PlannerNodeSettings(NodeSettings, LockstepSettings, RobotSettings):
    """mpc_planner's own parameters (the MPC's are MpcSettings). `lockstep`: trigger on
    joint_states at tick stamps instead of a timer."""

    tick_tolerance: float = field(default=0.001, metadata=param(
        'a joint_states stamp within this of a multiple of dt is a tick (lockstep)', 's',
        low=0.0, high=0.5, read_only=True))
    reach_tolerance: float = field(default=0.01, metadata=param(
        'goal reached when max |q − x_f| ≤ this', 'rad', low=1e-6, high=1.0))
    deadline: float = field(default=0.05, metadata=param(
        'a solve longer than this (wall time) is replaced by the safe command; 0 = off; '
        'ignored in lockstep', 's', low=0.0, high=10.0))
    state_timeout: float = field(default=0.5, metadata=param(
        'no planning (decelerating command) when the latest joint_states is older than this '
        'on the node clock; 0 = off', 's', low=0.0, high=60.0))
    feedback_period: float = field(default=0.1, metadata=param(
        'least interval between move_to_goal feedback messages (wall time; they are sent '
        'after planner ticks)', 's', low=0.0, high=10.0, read_only=True))

    @property
    def solve_deadline(self) -> float:
        """The deadline the session applies (none in lockstep)."""
        return 0.0 if self.lockstep else self.deadline


class MpcPlannerNode(FlexarmNode):
    """The mpc_planner node (see module docstring)."""

    node_settings = PlannerNodeSettings
    core_settings = (MpcSettings,)
    watched_inputs = ('joint_states',)

    def __init__(self, parameter_overrides=None, **node_kwargs) -> None:
        super().__init__('mpc_planner', parameter_overrides, **node_kwargs)
        s, mpc = self.settings, self.config[MpcSettings]
        self.session = _build_session(s, mpc)
        self.joint_names = self.session.joint_names
        self._q = None
        self._v = None
        self._q_stamp_ns = 0
        self._q_received_ns = 0
        self._ref_pub = self.publisher('velocity_reference')
        self._traj_pub = self.publisher('planned_trajectory')
        # joint_states (500 Hz) kept serialized, decoded only when a plan needs it (20 Hz)
        # (FlexarmNode.subscribe's input watch kept: _watched notes each arrival)
        # timer mode: taken at each tick (no per-sample callback); lockstep: each sample is
        # looked at (its stamp decides whether this tick plans)
        self._js_poll = None if s.lockstep else self.polled('joint_states', self.get_clock())
        self._js = self._js_poll.latest if self._js_poll is not None else subscribe_latest(
            self, 'joint_states', self.get_clock(),
            self._watched('joint_states', self._on_joint_states))
        self._js_read = None
        self.subscribe('goal', self._on_goal, messages=True)
        self._action = GoalActionServer(self, ActionGoals(self.session), s.feedback_period,
                                        self._report_goal_event)
        self._stale_status_at = 0.0
        if not s.lockstep:
            self.create_timer(mpc.dt, self._on_timer)
        self.get_logger().info(
            f'planning {",".join(self.joint_names)} every {mpc.dt} s '
            f'(K={mpc.horizon}, β={mpc.beta}, solver {mpc.solver}, metric {mpc.metric}, '
            f'{"lockstep" if s.lockstep else "timer"})')

    def apply_settings(self, new, changed) -> None:
        s = new[PlannerNodeSettings]
        self.session.apply(new[MpcSettings], s.reach_tolerance, s.solve_deadline)

    # ------------------------------------------------------------------ callbacks
    def _read_joint_states(self) -> None:
        """Decode the latest joint_states sample into _q/_v, once per sample; one that does not
        decode or is non-finite is ignored (counted) and _q stays the last good one."""
        js = self._js
        if js.data is None or js.data is self._js_read:
            return
        self._js_read = js.data
        try:
            msg = js.latest()
            q = read_joint_field(msg, 'position', self.joint_names, what='joint_states.position')
            v = read_joint_field(msg, 'velocity', self.joint_names,
                                 what='joint_states.velocity') if len(msg.velocity) else None
        except ContractError as err:
            self.session.ignore_sample()
            self.reject('joint_states', err)
            return
        self.counters.ok('joint_states')
        self._q, self._v = q, v
        self._q_stamp_ns = stamp_to_ns(msg.header.stamp)
        self._q_received_ns = js.received_ns

    def _on_joint_states(self, js) -> None:
        if not self.settings.lockstep:
            return                  # timer mode: _on_timer reads the latest sample
        try:
            stamp = js.stamp_ns     # the header only
        except ContractError as err:
            self.session.ignore_sample()
            self.reject('joint_states', err)
            return
        dt_ns = int(round(self.config[MpcSettings].dt * NS_PER_S))
        k = int(round(stamp / dt_ns))
        if abs(stamp - k * dt_ns) > self.settings.tick_tolerance * NS_PER_S:
            return
        # plant_sim resends t_k for late joiners: answered again, never re-solved
        if self.answers.answer(stamp):
            return
        self._read_joint_states()
        if self._q is not None and self._q_stamp_ns == stamp:   # this tick's sample decoded
            self._plan(stamp)

    def _on_timer(self) -> None:
        self.poll(self._js_poll)
        self._read_joint_states()
        if self._q is None:
            return
        timeout = self.settings.state_timeout
        age = (self.get_clock().now().nanoseconds - self._q_received_ns) / NS_PER_S
        if timeout > 0 and age > timeout:
            tick = self.session.stale(self._q)
            if tick.publish:
                self._publish_reference(self._q_stamp_ns, tick.u0)
            text = f'joint_states {age:.2f} s old: decelerating'
            self.warn_throttled('stale', text, 2.0)
            now = time.monotonic()
            if now - self._stale_status_at >= STALE_STATUS_S:     # the loss, on status
                self._stale_status_at = now
                self.publish_status(self._q_stamp_ns, Level.WARN, text,
                                    {**tick.values, **self.input_values()},
                                    self.get_fully_qualified_name())
            return
        self._plan(self._q_stamp_ns)

    def _on_goal(self, msg) -> None:
        event = self.session.on_goal(list(msg.name), list(msg.position), msg.header.frame_id)
        self._report_goal_event(event)
        self._action.check()        # an action goal this message replaced ends

    def _report_goal_event(self, event) -> None:
        """A goal, cancel or rejection (topic or action) in the log and on status."""
        if event.kind == 'rejected':
            self.get_logger().error(f'goal {event.goal_id} rejected: {event.reason}')
            level, text = Level.ERROR, f'goal {event.goal_id} rejected: {event.reason}'
        elif event.kind == 'cancelled':
            self.get_logger().info(f'goal cancelled ({event.goal_id}): decelerating to rest')
            level, text = Level.OK, 'goal cancelled: decelerating to rest'
        else:
            goal_text = ', '.join(f'{v:.4g}' for v in event.goal)
            log = self.get_logger().debug if event.reason == REPEAT else self.get_logger().info
            log(f'goal {event.goal_id} accepted: [{goal_text}] rad')
            level, text = Level.OK, f'goal {event.goal_id} accepted'
        values = {'event': event.kind, 'goal_id': event.goal_id, 'reason': event.reason,
                  'state': self.session.state, 'instance': self.session.instance,
                  'goal': ' '.join(f'{v:.6g}' for v in event.goal)}
        self.publish_status(self.get_clock().now().nanoseconds, level, text, values,
                            self.get_fully_qualified_name(), health=False)

    # ------------------------------------------------------------------ planning
    def _plan(self, stamp_ns: int) -> None:
        tick = self.session.tick(self._q, self._v)
        res = tick.result
        if tick.publish:
            self._publish_reference(stamp_ns, tick.u0)
        if tick.publish and self._traj_pub.get_subscription_count() > 0:   # only for a listener
            dt = self.session.planner.settings.dt
            K = res.u.shape[0]
            velocities = np.vstack([res.u, np.zeros((1, res.u.shape[1]))])
            traj = Trajectory(self.joint_names, np.arange(K + 1) * dt, res.x, velocities)
            self._traj_pub.publish(make_joint_trajectory(traj, stamp_ns))
        self._action.after_tick(tick)
        if tick.warn:
            self.warn_throttled('tick', tick.warn)
        level = Level.WARN if tick.warn else Level.OK
        message = f'{tick.state}: distance {res.distance:.4f} rad' + (
            f'; {tick.warn}' if tick.warn else '')
        self.publish_status(stamp_ns, level, message, tick.values,
                            self.get_fully_qualified_name())

    def close(self) -> None:
        self._action.close()

    def _publish_reference(self, stamp_ns: int, u0) -> None:
        u0 = self.finite_or(u0, np.zeros(len(self.joint_names)), 'velocity reference')
        self.answers.publish(stamp_ns, [(self._ref_pub, make_joint_state(
            self.joint_names, stamp_ns, velocity=u0))])


def _build_session(s: PlannerNodeSettings, mpc: MpcSettings):
    from flexarm_nodes.planning.factory import build_planner
    from flexarm_nodes.planning.session import PlannerSession

    try:
        planner, names = build_planner(s.robot, mpc)
    except (ConfigError, ValueError) as err:
        raise ConfigError(f'mpc_planner: {err}') from None
    return PlannerSession(planner, names, s.reach_tolerance, s.solve_deadline,
                          quiet_until_goal=not s.lockstep)


def main(argv: list[str] | None = None) -> int:
    return run_node(lambda: MpcPlannerNode(), 'mpc_planner', argv)


if __name__ == '__main__':
    sys.exit(main())
