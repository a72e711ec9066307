"""velocity_controller node: PI joint velocity loop on μ + ξ → motor_effort.

Thin wrapper around :class:`flexarm_nodes.control.velocity_loop.VelocityController`
(docs/architecture.md, Layers). Event-driven (Timing and lockstep protocol): each
joint_states(t_k) computes one torque, published on motor_effort stamped t_k. With `lockstep`
it first waits for damping_velocity(t_k) (`wait_for_damping`) and, at planner ticks (t_k a
multiple of `reference_period`), for velocity_reference(t_k). μ comes from velocity_reference
(JointState velocity, by name) or velocity_controller/commands (Float64MultiArray in joint
order); ξ from damping_velocity; trajectories from trajectory_command or the
`follow_joint_trajectory` action (nodes/trajectory_action.py). Malformed messages
(NaN/Inf, wrong length, unknown joint) are ignored, counted on `status` and logged
(throttled); rejected trajectories are reported with their reason and nothing moves. Time is
the stamp of the latest joint_states.
"""
from __future__ import annotations

import sys
from dataclasses import dataclass, field

import numpy as np

from flexarm_msgs_py.convert import (
    NS_PER_S,
    joint_state_bytes,
    read_float64_array,
    read_joint_field,
    read_joint_trajectory,
    stamp_to_ns,
)
from flexarm_msgs_py.errors import ContractError
from flexarm_msgs_py.values import Level
from flexarm_nodes.control.cascade import LimitSettings, PiSettings, build_limits, build_pi
from flexarm_nodes.control.errors import ControlConfigError, TrajectoryRejected
from flexarm_nodes.control.gravity import GravityFeedForward
from flexarm_nodes.control.inputs import StampGate
from flexarm_nodes.control.trajectory_goal import TrajectoryGoalSettings
from flexarm_nodes.control.velocity_loop import LoopSettings, VelocityController
from flexarm_nodes.nodes.base import (
    INPUT_LOSS_S,
    FlexarmNode,
    LockstepSettings,
    RobotSettings,
    StatusSettings,
)
from flexarm_nodes.nodes.cascade_common import load_robot
from flexarm_nodes.nodes.trajectory_action import FollowTrajectoryServer
from flexarm_nodes.parameters import param
from flexarm_nodes.runtime.node_main import run_node

TICK_TOLERANCE_NS = 10_000   # a stamp within 10 µs of a multiple of reference_period is a tick


@dataclass(frozen=True)
class VelocityNodeSettings(StatusSettings, LockstepSettings, RobotSettings):
    """velocity_controller's own parameters (the loop's are its cores' settings)."""

    wait_for_damping: bool = field(default=False, metadata=param(
        'lockstep: wait for damping_velocity(t_k)', read_only=True))
    reference_period: float = field(default=0.0, metadata=param(
        'lockstep: at stamps that are multiples of this, wait for velocity_reference(t_k) '
        '(0 = never wait)', 's', low=0.0, high=10.0, read_only=True))
    nominal_dt: float = field(default=0.002, metadata=param(
        'dt of the first step (later: stamp differences)', 's', low=1e-5, high=1.0,
        read_only=True))
    gravity_feedforward: bool = field(default=True, metadata=param(
        "add the model's gravity holding torque g(q) to the PI torque, so the arm is held "
        'from the first cycle (robots with gravity)', read_only=True))


class VelocityControllerNode(FlexarmNode):
    """The velocity_controller node (module docstring)."""

    node_settings = VelocityNodeSettings
    core_settings = (PiSettings, LimitSettings, LoopSettings, TrajectoryGoalSettings)
    watched_inputs = ('joint_states',)

    def __init__(self, parameter_overrides=None, **node_kwargs) -> None:
        super().__init__('velocity_controller', parameter_overrides, **node_kwargs)
        self.robot = load_robot(self.settings.robot)
        self.names = self.robot.joint_names
        self.n = len(self.names)
        pi, limits = self._build(self.config)
        loop = self.config[LoopSettings]
        g = self.robot.gravity if self.settings.gravity_feedforward else None
        self.ctl = VelocityController(self.names, pi, limits,
                                      reference_timeout=loop.reference_timeout,
                                      damping_timeout=loop.damping_timeout, k_pos=loop.k_pos,
                                      start_tolerance=loop.start_tolerance,
                                      damping_velocity_max=loop.damping_velocity_max,
                                      resume_gap=loop.resume_gap,
                                      gravity=None if g is None else
                                      GravityFeedForward(g, self.n),
                                      resume_dt=self.settings.nominal_dt)
        self.gate = StampGate()
        self.now_ns = 0
        self.prev_ns: int | None = None
        self.pending = None
        self.q_now: np.ndarray | None = None     # None until the first joint_states
        self.source = 'none'
        self.steps = 0
        self.pub = self.publisher('motor_effort')
        for key, cb in (('joint_states', self._on_joint_states),
                        ('velocity_reference', self._on_reference),
                        ('velocity_commands', self._on_commands),
                        ('trajectory_command', self._on_trajectory)):
            self.subscribe(key, cb)
        # ξ: a callback when a lockstep step waits for it; otherwise the newest one is taken
        # at each step (no executor dispatch per 500 Hz sample)
        s = self.settings
        self._xi_poll = None
        if s.lockstep and s.wait_for_damping:
            self.subscribe('damping_velocity', self._on_damping)
        else:
            self._xi_poll = self.polled('damping_velocity')
            self._xi_read = None
        self.fjt = FollowTrajectoryServer(self, self.config[TrajectoryGoalSettings])

    # ------------------------------------------------------------ settings
    def _build(self, config):
        r = self.robot
        try:
            return (build_pi(r.inertia, r.torque_limits, config[PiSettings]),
                    build_limits(self.n, config[LimitSettings], r.position_limits,
                                 r.velocity_limits))
        except ControlConfigError as err:
            raise ValueError(str(err)) from None

    def apply_settings(self, new, changed) -> None:
        self.ctl.apply(*self._build(new), new[LoopSettings])
        self.fjt.settings = new[TrajectoryGoalSettings]     # for the next goal

    # ------------------------------------------------------------ inputs
    def _on_reference(self, msg) -> None:
        try:
            mu = read_joint_field(msg, 'velocity', self.names, what='velocity_reference')
        except ContractError as err:
            self.reject('velocity_reference', err)
            return
        self.counters.ok('velocity_reference')
        self.ctl.set_reference(self.now_ns / NS_PER_S, mu)
        self.gate.arrived('velocity_reference', stamp_to_ns(msg.header.stamp))
        self._try_step()

    def _on_commands(self, msg) -> None:
        try:
            mu = read_float64_array(msg, self.n, 'velocity_controller/commands.data')
        except ContractError as err:
            self.reject('velocity_commands', err)
            return
        self.counters.ok('velocity_commands')
        self.ctl.set_reference(self.now_ns / NS_PER_S, mu)

    def _on_damping(self, msg) -> None:
        if self._take_damping(msg):
            self.gate.arrived('damping_velocity', stamp_to_ns(msg.header.stamp))
            self._try_step()

    def _take_damping(self, msg) -> bool:
        try:
            xi = read_joint_field(msg, 'velocity', self.names, what='damping_velocity')
        except ContractError as err:
            self.reject('damping_velocity', err)
            return False
        self.counters.ok('damping_velocity')
        # ξ is as old as the strain it was computed from: fed at its stamp, so a damping node
        # that lags (a loaded machine) is dropped instead of adding phase lag to the modes
        self.ctl.set_damping(stamp_to_ns(msg.header.stamp) / NS_PER_S, xi)
        return True

    def _poll_damping(self) -> None:
        latest = self.poll(self._xi_poll)
        if latest.data is None or latest.data is self._xi_read:
            return
        self._xi_read = latest.data
        try:
            msg = latest.latest()
        except ContractError as err:
            self.reject('damping_velocity', err)
            return
        self._take_damping(msg)

    def _on_trajectory(self, msg) -> None:
        try:
            traj = read_joint_trajectory(msg, self.names)
            start = stamp_to_ns(msg.header.stamp)
            t_start = start / NS_PER_S if start > self.now_ns else None
            self.ctl.load_trajectory(traj, self.now_ns / NS_PER_S, self.q_now, t_start)
        except (ContractError, TrajectoryRejected) as err:
            self.counters.bad('trajectory_command', err)
            text = f'trajectory rejected: {err}'
            self.get_logger().error(text)
            self.events.append(text)
            self._publish_status(level=Level.WARN, message=text)
            return
        self.counters.ok('trajectory_command')
        self.fjt.replaced('a trajectory_command message')
        text = (f'trajectory accepted: {len(traj.times)} points, '
                f'{float(traj.times[-1]):.3g} s')
        self.get_logger().info(text)
        self._publish_status(message=text)

    def _on_joint_states(self, msg) -> None:
        try:
            q = read_joint_field(msg, 'position', self.names, what='joint_states.position')
            v = read_joint_field(msg, 'velocity', self.names, what='joint_states.velocity')
        except ContractError as err:
            self.reject('joint_states', err)
            return
        stamp = stamp_to_ns(msg.header.stamp)
        if self.answers.answer(stamp):
            return
        self.now_ns = max(self.now_ns, stamp)
        self.q_now = q
        self.pending = (stamp, q, v)
        self._try_step()

    # ------------------------------------------------------------ step
    def _needs(self, stamp: int):
        s = self.settings
        if not s.lockstep:
            return ()
        needs = []
        if s.wait_for_damping:
            needs.append(('damping_velocity', stamp))
        per = int(round(s.reference_period * NS_PER_S))
        if per > 0 and stamp % per < TICK_TOLERANCE_NS:
            needs.append(('velocity_reference', stamp))
        return needs

    def _try_step(self) -> None:
        if self.pending is None:
            return
        stamp, q, v = self.pending
        if not self.gate.ready(self._needs(stamp)):
            return
        self.pending = None
        if self._xi_poll is not None:
            self._poll_damping()
        dt = self.settings.nominal_dt if self.prev_ns is None or stamp <= self.prev_ns \
            else (stamp - self.prev_ns) / NS_PER_S
        self.prev_ns = stamp
        out = self.ctl.step(stamp / NS_PER_S, dt, q, v)
        self.steps += 1
        tau = self.finite_or(out.torque, np.zeros(self.n), 'torque')
        self.answers.publish(stamp, [(self.pub, joint_state_bytes(self.names, stamp,
                                                                   effort=tau))])
        self.source = out.source
        self.fjt.on_step(stamp, q, v)      # after the torque is out: goal checks, feedback

    # ------------------------------------------------------------ status
    def periodic_status(self) -> None:
        lost = [k for k, _age in self.lost_inputs() if k == 'joint_states']
        if lost and self.fjt.active is not None:
            self.fjt.abort(f'no joint_states for more than {INPUT_LOSS_S:g} s')
        self._publish_status()

    def close(self) -> None:
        self.fjt.close()

    def _publish_status(self, level: Level | None = None, message: str = '') -> None:
        c = self.ctl
        vals = {'steps': self.steps, 'reference_source': self.source,
                'trajectories_accepted': c.executor.accepted,
                'trajectories_rejected': c.executor.rejected,
                'reference_stale_events': c.ref_watchdog.stale_events,
                'damping_stale_events': c.damp_watchdog.stale_events,
                'torque_saturated': int(np.any(c.pi.saturated)),
                'resumes_after_gap': c.resumes, **self.fjt.status_values(),
                **self.input_values()}
        vals['nonfinite_outputs'] = c.nonfinite_outputs + self.nonfinite_outputs
        self.publish_status(self.now_ns, level or self.inputs_level(), message or 'running',
                            vals)


def main(argv: list[str] | None = None, parameter_overrides=None) -> int:
    return run_node(lambda: VelocityControllerNode(parameter_overrides), 'velocity_controller',
                    argv)


if __name__ == '__main__':
    sys.exit(main())
