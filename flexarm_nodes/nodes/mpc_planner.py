"""mpc_planner node: seed 002's elasticity-aware MPC as the outer cascade (DESIGN §4).

Thin wrapper around :class:`flexarm_nodes.planning.session.PlannerSession`:
- subscribes ``joint_states`` (kept serialized, decoded when a plan reads it) and ``goal``;
  publishes ``velocity_reference`` (μ = u_0, stamped with the joint_states stamp it was planned
  from), ``planned_trajectory`` (x_0..x_K, u_k; only while it has a subscriber) and
  ``status`` after every solve (state, goal id, solve time, iterations, cost, f11, distance…);
- timing: every ``dt`` on the node clock (sim time under ``use_sim_time``); with
  ``lockstep: true`` instead triggered by joint_states whose stamp is a multiple of dt (within
  ``tick_tolerance``), as plant_sim's lockstep protocol expects (TEAM.md);
- goals: JointState positions (names optional); an **empty** goal message cancels (smooth
  stop); invalid goals are rejected with a one-line reason on ``status`` and in the log, and
  nothing moves; a new goal preempts the old one.
"""
from __future__ import annotations

import math
import sys

import numpy as np
from rclpy.node import Node

from flexarm_msgs_py.convert import (
    make_joint_state,
    make_joint_trajectory,
    make_status,
    read_joint_field,
    stamp_to_ns,
)
from flexarm_msgs_py.errors import ContractError
from flexarm_msgs_py.qos import topic_qos
from flexarm_msgs_py.topics import topic
from flexarm_msgs_py.values import Level, StatusEntry, Trajectory
from flexarm_nodes.errors import ConfigError
from flexarm_nodes.nodes.params import ParamSpec, declare_all
from flexarm_nodes.nodes.streams import subscribe_latest
from flexarm_nodes.planning.settings import METRICS, SOLVERS, TERMINALS, MpcSettings
from flexarm_nodes.runtime.node_main import run_node


def _finite_list(value) -> str | None:
    if len(value) == 0 or not all(math.isfinite(float(v)) for v in value):
        return 'expected finite values, one per joint'
    return None


def planner_params() -> tuple[ParamSpec, ...]:
    s = MpcSettings()
    return (
        ParamSpec('robot', 'tudora3', 'robot name or YAML path (joint names, kinematics)',
                  read_only=True),
        ParamSpec('dt', s.dt, 'planning period and grid step Δt', 's', 0.005, 1.0,
                  read_only=True),
        ParamSpec('horizon', s.horizon, 'number of control intervals K', '', 2, 1000,
                  read_only=True),
        ParamSpec('x_min', list(s.x_min), 'lower joint-angle bound x_min (Table 1 '
                  'defaults are tudora3\'s)', 'rad',
                  read_only=True, check=_finite_list),
        ParamSpec('x_max', list(s.x_max), 'upper joint-angle bound x_max', 'rad',
                  read_only=True, check=_finite_list),
        ParamSpec('u_max', s.u_max[0], 'velocity bound |u| ≤ u_max (all joints)', 'rad/s',
                  1e-3, 10.0, read_only=True),
        ParamSpec('a_max', s.a_max[0], 'acceleration bound |Δu|/Δt ≤ a_max', 'rad/s^2', 1e-3,
                  100.0, read_only=True),
        ParamSpec('alpha', s.alpha, 'weight α of c_Q in c_Q(α + β c_C)', '', 0.0, 1e3,
                  read_only=True),
        ParamSpec('beta', s.beta, 'controllability weight β (0 = conventional planner)', '',
                  0.0, 1e3),
        ParamSpec('eps', s.eps, 'smoothing ε of |·| ≈ sqrt(·² + ε)', '', 1e-9, 1.0,
                  read_only=True),
        ParamSpec('terminal', s.terminal, 'terminal treatment (l1: exact penalty, hard: '
                  'x_K = x_f, none)', choices=TERMINALS, read_only=True),
        ParamSpec('terminal_weight', s.terminal_weight, 'weight w of the L1 terminal penalty',
                  '', 1e-3, 1e9, read_only=True),
        ParamSpec('metric', s.metric, 'controllability metric', choices=METRICS,
                  read_only=True),
        ParamSpec('solver', s.solver, 'solver: sqp (real-time SQP), fatrop or ipopt (NLP)',
                  choices=SOLVERS, read_only=True),
        ParamSpec('tol', s.tol, 'solver tolerance', '', 1e-12, 1.0, read_only=True),
        ParamSpec('max_iter', s.max_iter, 'solver iteration limit', '', 1, 10000,
                  read_only=True),
        ParamSpec('lockstep', False, 'trigger on joint_states at tick stamps instead of a '
                  'timer (plant_sim lockstep)', read_only=True),
        ParamSpec('tick_tolerance', 0.001, 'a joint_states stamp within this of a multiple '
                  'of dt is a tick (lockstep)', 's', 0.0, 0.5, read_only=True),
        ParamSpec('reach_tolerance', 0.01, 'goal reached when max |q − x_f| ≤ this', 'rad',
                  1e-6, 1.0),
        ParamSpec('deadline', 0.05, 'a solve longer than this (wall time) is replaced by the '
                  'safe command; 0 = off; ignored in lockstep', 's', 0.0, 10.0),
        ParamSpec('state_timeout', 0.5, 'no planning (decelerating command) when the latest '
                  'joint_states is older than this on the node clock; 0 = off', 's', 0.0,
                  60.0),
    )


class MpcPlannerNode(Node):
    """The mpc_planner node (see module docstring)."""

    def __init__(self, parameter_overrides=None) -> None:
        super().__init__('mpc_planner', parameter_overrides=parameter_overrides or [])
        self.exit_code = None
        p = declare_all(self, planner_params(), self._on_params)
        self._p = p
        self.session = _build_session(p)
        self.joint_names = self.session.joint_names
        self._q = None
        self._q_stamp_ns = 0
        self._q_received_ns = 0
        self._last_tick = None
        self._last_ref = None

        def pub(key):
            spec = topic(key)
            return self.create_publisher(spec.msg_class(), spec.name, topic_qos(key))

        self._ref_pub = pub('velocity_reference')
        self._traj_pub = pub('planned_trajectory')
        self._status_pub = pub('status')
        goal = topic('goal')
        # joint_states (500 Hz) kept serialized, decoded only when a plan needs it (20 Hz)
        self._js = subscribe_latest(self, 'joint_states', self.get_clock(),
                                    self._on_joint_states)
        self._js_decoded = None
        self.create_subscription(goal.msg_class(), goal.name, self._on_goal, topic_qos('goal'))
        if not p['lockstep']:
            self.create_timer(p['dt'], self._on_timer)
        self.get_logger().info(
            f'planning {",".join(self.joint_names)} every {p["dt"]} s '
            f'(K={p["horizon"]}, β={p["beta"]}, solver {p["solver"]}, metric {p["metric"]}, '
            f'{"lockstep" if p["lockstep"] else "timer"})')

    # ------------------------------------------------------------------ callbacks
    def _on_params(self, changed: dict) -> None:
        if 'beta' in changed:
            self.session.planner.set_beta(changed['beta'])
        if 'reach_tolerance' in changed:
            self.session.reach_tolerance = changed['reach_tolerance']
        if 'deadline' in changed:
            self.session.deadline = 0.0 if self._p['lockstep'] else changed['deadline']

    def _read_joint_states(self) -> None:
        """Decode the latest joint_states sample into _q (once per sample; a sample that does
        not decode or lacks a joint is ignored: _q stays the last good one)."""
        js = self._js
        if js.data is None or js.data is self._js_decoded:
            return
        self._js_decoded = js.data
        try:
            msg = js.latest()
            q = read_joint_field(msg, 'position', self.joint_names, what='joint_states.position')
        except ContractError as err:
            self.get_logger().warn(f'ignoring joint_states: {err}',
                                   throttle_duration_sec=2.0)
            return
        self._q = q
        self._q_stamp_ns = stamp_to_ns(msg.header.stamp)
        self._q_received_ns = js.received_ns

    def _on_joint_states(self, js) -> None:
        if not self._p['lockstep']:
            return                  # timer mode: _on_timer reads the latest sample
        try:
            stamp = js.stamp_ns
        except ContractError as err:
            self.get_logger().warn(f'ignoring joint_states: {err}',
                                   throttle_duration_sec=2.0)
            return
        dt_ns = int(round(self._p['dt'] * 1e9))
        k = int(round(stamp / dt_ns))
        if abs(stamp - k * dt_ns) <= self._p['tick_tolerance'] * 1e9:
            if k != self._last_tick:
                self._read_joint_states()
                if self._q is None or self._q_stamp_ns != stamp:
                    return          # this tick's sample did not decode
                self._last_tick = k
                self._plan(stamp)
            elif self._last_ref is not None and self._last_ref[0] == stamp:
                # plant_sim resends t_k for late joiners: answer again, no re-solve
                self._ref_pub.publish(self._last_ref[1])

    def _on_timer(self) -> None:
        self._read_joint_states()
        if self._q is None:
            return
        timeout = self._p['state_timeout']
        age = (self.get_clock().now().nanoseconds - self._q_received_ns) * 1e-9
        if timeout > 0 and age > timeout:
            self._publish_reference(self._q_stamp_ns, self.session.planner.fallback(
                self._q, 'stale joint_states').u0)
            self.get_logger().warn(f'joint_states {age:.2f} s old: decelerating',
                                   throttle_duration_sec=2.0)
            return
        self._plan(self._q_stamp_ns)

    def _on_goal(self, msg) -> None:
        event = self.session.on_goal(list(msg.name), list(msg.position), msg.header.frame_id)
        if event.kind == 'rejected':
            self.get_logger().error(f'goal {event.goal_id} rejected: {event.reason}')
            level, text = Level.ERROR, f'goal {event.goal_id} rejected: {event.reason}'
        elif event.kind == 'cancelled':
            self.get_logger().info(f'goal cancelled ({event.goal_id}): decelerating to rest')
            level, text = Level.OK, 'goal cancelled: decelerating to rest'
        else:
            goal_text = ', '.join(f'{v:.4g}' for v in event.goal)
            self.get_logger().info(f'goal {event.goal_id} accepted: [{goal_text}] rad')
            level, text = Level.OK, f'goal {event.goal_id} accepted'
        values = {'event': event.kind, 'goal_id': event.goal_id, 'reason': event.reason,
                  'state': self.session.state}
        self._status_pub.publish(make_status(self.get_clock().now().nanoseconds, [
            StatusEntry('mpc_planner', level, text, self.get_fully_qualified_name(), values)]))

    # ------------------------------------------------------------------ planning
    def _plan(self, stamp_ns: int) -> None:
        tick = self.session.tick(self._q)
        self._publish_reference(stamp_ns, tick.u0)
        res = tick.result
        if self._traj_pub.get_subscription_count() > 0:   # built only for a listener
            dt = self.session.planner.settings.dt
            K = res.u.shape[0]
            velocities = np.vstack([res.u, np.zeros((1, res.u.shape[1]))])
            traj = Trajectory(self.joint_names, np.arange(K + 1) * dt, res.x, velocities)
            self._traj_pub.publish(make_joint_trajectory(traj, stamp_ns))
        if tick.warn:
            self.get_logger().warn(tick.warn, throttle_duration_sec=1.0)
        level = Level.WARN if tick.warn else Level.OK
        message = f'{tick.state}: distance {res.distance:.4f} rad' + (
            f'; {tick.warn}' if tick.warn else '')
        self._status_pub.publish(make_status(stamp_ns, [StatusEntry(
            'mpc_planner', level, message, self.get_fully_qualified_name(), tick.values)]))

    def _publish_reference(self, stamp_ns: int, u0) -> None:
        msg = make_joint_state(self.joint_names, stamp_ns, velocity=u0)
        self._last_ref = (stamp_ns, msg)
        self._ref_pub.publish(msg)


def _build_session(p: dict):
    from flexarm_nodes.planning.factory import build_session

    settings_kw = dict(horizon=p['horizon'], dt=p['dt'], x_min=tuple(p['x_min']),
                       x_max=tuple(p['x_max']), u_max=p['u_max'], a_max=p['a_max'],
                       alpha=p['alpha'], beta=p['beta'], eps=p['eps'], terminal=p['terminal'],
                       terminal_weight=p['terminal_weight'], metric=p['metric'],
                       solver=p['solver'], tol=p['tol'], max_iter=p['max_iter'])
    try:
        return build_session(p['robot'], settings_kw, p['reach_tolerance'],
                             0.0 if p['lockstep'] else p['deadline'])
    except (ConfigError, ValueError) as err:
        raise ConfigError(f'mpc_planner: {err}') from None


def main(argv: list[str] | None = None) -> int:
    return run_node(lambda: MpcPlannerNode(), 'mpc_planner', argv)


if __name__ == '__main__':
    sys.exit(main())
