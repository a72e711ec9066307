"""velocity_controller node: PI joint velocity loop on μ + ξ → motor_effort (DESIGN §4).

Thin wrapper around :class:`flexarm_nodes.control.velocity_loop.VelocityController`.
Event-driven (TEAM lockstep protocol): each joint_states(t_k) computes one torque, published
on motor_effort stamped t_k. With `lockstep` it first waits for damping_velocity(t_k)
(`wait_for_damping`) and, at planner ticks (t_k a multiple of `reference_period`), for
velocity_reference(t_k). μ comes from velocity_reference (JointState velocity, by name) or
velocity_controller/commands (Float64MultiArray in joint order); ξ from damping_velocity;
trajectories from trajectory_command. Malformed messages (NaN/Inf, wrong length, unknown
joint) are ignored, counted on `status` and logged (throttled); rejected trajectories are
reported with their reason and nothing moves. Time is the stamp of the latest joint_states.
"""
from __future__ import annotations

import sys

import numpy as np
from rclpy.node import Node

from flexarm_msgs_py.convert import (
    joint_state_bytes,
    read_float64_array,
    read_joint_field,
    read_joint_trajectory,
    stamp_to_ns,
)
from flexarm_msgs_py.errors import ContractError
from flexarm_msgs_py.qos import topic_qos
from flexarm_msgs_py.topics import topic
from flexarm_msgs_py.values import Level
from flexarm_nodes.control.cascade import LimitSettings, PiSettings, build_limits, build_pi
from flexarm_nodes.control.errors import ControlConfigError, TrajectoryRejected
from flexarm_nodes.control.gravity import GravityFeedForward
from flexarm_nodes.control.inputs import InputCounters, StampGate
from flexarm_nodes.control.pi import ANTI_WINDUP
from flexarm_nodes.control.velocity_loop import VelocityController
from flexarm_nodes.nodes.cascade_common import StatusPublisher, load_robot, warn_throttled
from flexarm_nodes.nodes.params import ParamSpec, declare_all, thread_priority_param
from flexarm_nodes.nodes.streams import subscribe_stream
from flexarm_nodes.runtime.node_main import run_node

NS = 1_000_000_000


def _nonneg_list(v) -> str | None:
    if any((not np.isfinite(x)) or x < 0 for x in v):
        return 'entries must be finite and >= 0'
    return None


def _pos_list(v) -> str | None:
    if any(not (x > 0) for x in v):
        return 'entries must be > 0'
    return None


def velocity_controller_params() -> tuple[ParamSpec, ...]:
    return (
        ParamSpec('robot', 'piezo_link', 'shipped robot name or robot YAML path',
                  read_only=True),
        ParamSpec('bandwidth_hz', 8.0, 'PI closed-loop bandwidth used when kp/ki are empty '
                  '(k_p = 2ζωJ, k_i = ω²J with the joint inertia J)', 'Hz', 0.01, 200.0),
        ParamSpec('pi_damping', 1.0, 'damping ratio ζ of the PI + inertia poles', '', 0.1,
                  5.0),
        ParamSpec('kp', [], 'proportional gains per joint (empty = from bandwidth_hz)',
                  'N·m·s/rad', check=_nonneg_list, array_type='double'),
        ParamSpec('ki', [], 'integral gains per joint (empty = from bandwidth_hz)',
                  'N·m/rad', check=_nonneg_list, array_type='double'),
        ParamSpec('torque_limit', [], 'torque limit per joint (empty = the actuator '
                  'limit)', 'N·m', check=_nonneg_list, array_type='double'),
        ParamSpec('anti_windup', 'back_calculation', 'integrator anti-windup',
                  choices=ANTI_WINDUP, read_only=True),
        ParamSpec('position_min', [], 'lower joint limits (empty = the robot\'s)', 'rad',
                  array_type='double'),
        ParamSpec('position_max', [], 'upper joint limits (empty = the robot\'s)', 'rad',
                  array_type='double'),
        ParamSpec('velocity_max', [], 'joint velocity limits (empty = the robot\'s, else '
                  '10)', 'rad/s', check=_nonneg_list,
                  array_type='double'),
        ParamSpec('acceleration_max', [80.0], 'joint acceleration limits for μ (one value '
                  'or one per joint)', 'rad/s²', check=_pos_list),
        ParamSpec('reference_timeout', 0.5, 'μ older than this ramps to zero at the '
                  'acceleration limit (0 = never stale)', 's', 0.0, 3600.0),
        ParamSpec('damping_timeout', 0.05, 'ξ older than this is dropped (0 = never stale)',
                  's', 0.0, 3600.0),
        ParamSpec('gravity_feedforward', True, 'add the model\'s gravity holding torque g(q) '
                  'to the PI torque, so the arm is held from the first cycle (robots with '
                  'gravity)', read_only=True),
        ParamSpec('k_pos', 5.0, 'trajectory position-correction gain', '1/s', 0.0, 1000.0),
        ParamSpec('start_tolerance', 0.05, 'a trajectory whose first point (at t = 0) is '
                  'farther than this from the joints is rejected', 'rad', 0.0, 10.0),
        ParamSpec('lockstep', False, 'wait for the inputs of step k before computing it',
                  read_only=True),
        ParamSpec('wait_for_damping', False, 'lockstep: wait for damping_velocity(t_k)',
                  read_only=True),
        ParamSpec('reference_period', 0.0, 'lockstep: at stamps that are multiples of this, '
                  'wait for velocity_reference(t_k) (0 = never wait)', 's', 0.0, 10.0,
                  read_only=True),
        ParamSpec('nominal_dt', 0.002, 'dt of the first step (later: stamp differences)',
                  's', 1e-5, 1.0, read_only=True),
        ParamSpec('status_period', 0.5, 'periodic status interval (wall time)', 's', 0.05,
                  60.0, read_only=True),
        thread_priority_param(),
    )


class VelocityControllerNode(Node):
    """The velocity_controller node (module docstring)."""

    def __init__(self, parameter_overrides=None) -> None:
        super().__init__('velocity_controller', parameter_overrides=parameter_overrides or [])
        self.p = declare_all(self, velocity_controller_params(), self._on_change)
        self.robot = load_robot(self.p['robot'])
        r = self.robot
        self.names = r.joint_names
        self.n = len(self.names)
        self.ctl = VelocityController(self.names, self._pi(self.p), self._limits(self.p),
                                      reference_timeout=self.p['reference_timeout'],
                                      damping_timeout=self.p['damping_timeout'],
                                      k_pos=self.p['k_pos'],
                                      start_tolerance=self.p['start_tolerance'],
                                      gravity=self._gravity(self.p))
        self.counters = InputCounters()
        self.gate = StampGate()
        self.now_ns = 0
        self.prev_ns: int | None = None
        self.pending = None
        self.q_now = np.zeros(self.n)
        self.source = 'none'
        self.last_msg = None
        self.resends = 0
        self.steps = 0
        self.events: list[str] = []
        q = topic_qos
        self.pub = self.create_publisher(topic('motor_effort').msg_class(),
                                         topic('motor_effort').name, q('motor_effort'))
        self.status = StatusPublisher(self, 'velocity_controller')
        for key, cb in (('joint_states', self._on_joint_states),
                        ('velocity_reference', self._on_reference),
                        ('velocity_commands', self._on_commands),
                        ('damping_velocity', self._on_damping),
                        ('trajectory_command', self._on_trajectory)):
            subscribe_stream(self, key, cb, self._bad)
        self.create_timer(self.p['status_period'], self._publish_status)

    # ------------------------------------------------------------ parameters
    def _pi(self, p):
        def given(v):
            return tuple(v or ())
        s = PiSettings(bandwidth_hz=p['bandwidth_hz'], damping=p['pi_damping'],
                       kp=given(p['kp']), ki=given(p['ki']),
                       torque_limit=given(p['torque_limit']), anti_windup=p['anti_windup'])
        return build_pi(self.robot.inertia, self.robot.torque_limits, s)

    def _limits(self, p):
        r = self.robot

        def pick(v, default):
            return tuple(v) if v else tuple(default)
        vel = np.where(np.isfinite(r.velocity_limits), r.velocity_limits, 10.0)
        s = LimitSettings(pick(p['position_min'], r.position_limits[:, 0]),
                          pick(p['position_max'], r.position_limits[:, 1]),
                          pick(p['velocity_max'], vel), tuple(p['acceleration_max']))
        return build_limits(self.n, s)

    def _gravity(self, p):
        g = self.robot.gravity
        return GravityFeedForward(g, self.n) if g is not None and p['gravity_feedforward'] \
            else None

    def _on_change(self, changed: dict) -> None:
        p = {**self.p, **changed}
        try:
            pi = self._pi(p)
            limits = self._limits(p)
        except ControlConfigError as err:
            raise ValueError(str(err)) from None
        self.p = p
        pi.integral = self.ctl.pi.integral.copy()   # bumpless
        self.ctl.pi = pi
        self.ctl.limits = limits
        self.ctl.shaper.limits = limits
        self.ctl.executor.limits = limits
        self.ctl.ref_watchdog.timeout = p['reference_timeout']
        self.ctl.damp_watchdog.timeout = p['damping_timeout']
        self.ctl.executor.k_pos = p['k_pos']
        self.ctl.executor.start_tolerance = p['start_tolerance']
        self.events.append('parameters changed: ' + ', '.join(sorted(changed)))

    # ------------------------------------------------------------ inputs
    def _bad(self, name: str, err: Exception) -> None:
        key = self.counters.bad(name, err)
        warn_throttled(self, f'ignored {name} message ({key}): {err}')

    def _on_reference(self, msg) -> None:
        try:
            mu = read_joint_field(msg, 'velocity', self.names, what='velocity_reference')
        except ContractError as err:
            self._bad('velocity_reference', err)
            return
        self.counters.ok('velocity_reference')
        self.ctl.set_reference(self.now_ns / NS, mu)
        self.gate.arrived('velocity_reference', stamp_to_ns(msg.header.stamp))
        self._try_step()

    def _on_commands(self, msg) -> None:
        try:
            mu = read_float64_array(msg, self.n, 'velocity_controller/commands.data')
        except ContractError as err:
            self._bad('velocity_commands', err)
            return
        self.counters.ok('velocity_commands')
        self.ctl.set_reference(self.now_ns / NS, mu)

    def _on_damping(self, msg) -> None:
        try:
            xi = read_joint_field(msg, 'velocity', self.names, what='damping_velocity')
        except ContractError as err:
            self._bad('damping_velocity', err)
            return
        self.counters.ok('damping_velocity')
        stamp = stamp_to_ns(msg.header.stamp)
        self.ctl.set_damping(max(self.now_ns, stamp) / NS, xi)
        self.gate.arrived('damping_velocity', stamp)
        self._try_step()

    def _on_trajectory(self, msg) -> None:
        try:
            traj = read_joint_trajectory(msg, self.names)
            q = self.q_now
            start = stamp_to_ns(msg.header.stamp)
            t_start = start / NS if start > self.now_ns else None
            self.ctl.load_trajectory(traj, self.now_ns / NS, q, t_start)
        except (ContractError, TrajectoryRejected) as err:
            self.counters.bad('trajectory_command', err)
            text = f'trajectory rejected: {err}'
            self.get_logger().error(text)
            self.events.append(text)
            self._publish_status(level=Level.WARN, message=text)
            return
        self.counters.ok('trajectory_command')
        text = (f'trajectory accepted: {len(traj.times)} points, '
                f'{float(traj.times[-1]):.3g} s')
        self.get_logger().info(text)
        self._publish_status(message=text)

    def _on_joint_states(self, msg) -> None:
        try:
            q = read_joint_field(msg, 'position', self.names, what='joint_states.position')
            v = read_joint_field(msg, 'velocity', self.names, what='joint_states.velocity')
        except ContractError as err:
            self._bad('joint_states', err)
            return
        stamp = stamp_to_ns(msg.header.stamp)
        if self.prev_ns is not None and stamp <= self.prev_ns:
            # a lockstep resend of a step already computed: answer it again, never re-step
            if stamp == self.prev_ns and self.last_msg is not None:
                self.pub.publish(self.last_msg)
            self.resends += 1
            return
        self.now_ns = max(self.now_ns, stamp)
        self.q_now = q
        self.pending = (stamp, q, v)
        self._try_step()

    # ------------------------------------------------------------ step
    def _needs(self, stamp: int):
        p = self.p
        if not p['lockstep']:
            return ()
        needs = []
        if p['wait_for_damping']:
            needs.append(('damping_velocity', stamp))
        per = int(round(p['reference_period'] * NS))
        if per > 0 and stamp % per < NS // 100_000:   # within 10 µs of a tick
            needs.append(('velocity_reference', stamp))
        return needs

    def _try_step(self) -> None:
        if self.pending is None:
            return
        stamp, q, v = self.pending
        if not self.gate.ready(self._needs(stamp)):
            return
        self.pending = None
        dt = self.p['nominal_dt'] if self.prev_ns is None or stamp <= self.prev_ns \
            else (stamp - self.prev_ns) / NS
        self.prev_ns = stamp
        out = self.ctl.step(stamp / NS, dt, q, v)
        self.steps += 1
        self.last_msg = joint_state_bytes(self.names, stamp, effort=out.torque)
        self.pub.publish(self.last_msg)
        self.source = out.source

    # ------------------------------------------------------------ status
    def _publish_status(self, level: Level | None = None, message: str = '') -> None:
        ignored = self.counters.total_ignored()
        if level is None:
            level = Level.WARN if ignored else Level.OK
        vals = {'steps': self.steps, 'resends_answered': self.resends,
                'reference_source': self.source,
                'ignored_total': ignored, 'trajectories_accepted': self.ctl.executor.accepted,
                'trajectories_rejected': self.ctl.executor.rejected,
                'reference_stale_events': self.ctl.ref_watchdog.stale_events,
                'damping_stale_events': self.ctl.damp_watchdog.stale_events,
                'torque_saturated': int(np.any(self.ctl.pi.saturated)),
                'nonfinite_outputs': self.ctl.nonfinite_outputs}
        vals.update(self.counters.values())
        if self.events:
            vals['last_event'] = self.events[-1]
        self.status.publish(self.now_ns, level, message or 'running', vals)


def main(argv: list[str] | None = None, parameter_overrides=None) -> int:
    return run_node(lambda: VelocityControllerNode(parameter_overrides), 'velocity_controller',
                    argv)


if __name__ == '__main__':
    sys.exit(main())
