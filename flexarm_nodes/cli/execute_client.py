"""The rclpy side of `flexarm execute` (cli/cmd_execute.py): one trajectory file sent on
``trajectory_command`` to a running velocity_controller and followed to rest.

Sequence: wait (at most the discovery timeout) for the controller (its ``status``, a reader
on ``trajectory_command``), ``joint_states`` and, with ``--record``, the recorder's readers;
check the arm is at the trajectory's start; publish the trajectory stamped to start `lead`
seconds after the latest joint state (plant time: the controller starts it exactly then, so
a repeat of an unanswered message before the start is harmless); wait for the controller's
"trajectory accepted"/"trajectory rejected" on ``status``; show a progress bar over the move;
then watch the strain until it settles (metrics/settle_watch.py) or the settle timeout.

Ctrl-C sets a flag (rclpy's own handler is off): before the start or during the move a hold
is sent (one point at the predicted stopping position, the controller decelerates within its
acceleration limit and holds there); after the move nothing is sent (the controller holds
the goal). Exit 130.
"""
from __future__ import annotations

import math
import shutil
import signal
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from flexarm_msgs_py.values import Trajectory
from flexarm_nodes.control.limits import JointLimits
from flexarm_nodes.metrics.settle_watch import SettleWatch
from flexarm_nodes.offline.trajectory_file import PlannedTrajectory

SPIN_S = 0.02
RESEND_S = 0.2          # wall seconds between repeats of an unanswered trajectory
STALL_S = 5.0           # wall seconds without joint_states that end the watch
HOLD_ANSWER_S = 2.0     # wall seconds Ctrl-C waits for the controller's answer to the hold
CONTROLLER = 'velocity_controller'


@dataclass(frozen=True)
class ExecuteOptions:
    """namespace; discovery_timeout [s wall]; start_tolerance [rad]; lead [s]: plant time
    from the latest joint state to the start; threshold [µε] and hold [s] of the settling
    criterion; settle_timeout [s plant time after the move]; record: a bag directory or
    None; record_sim_time: the recorder logs /clock time."""

    namespace: str = '/flexarm'
    discovery_timeout: float = 10.0
    start_tolerance: float = 0.05
    lead: float = 0.5
    threshold: float = 1.0
    hold: float = 1.0
    settle_timeout: float = 30.0
    record: Path | None = None
    record_sim_time: bool = False


class Outcome(Exception):
    """End of an execution: exit code and the line to print (stderr for codes != 0)."""

    def __init__(self, code: int, text: str) -> None:
        super().__init__(text)
        self.code, self.text = code, text


def stop_point(q, v, limits: JointLimits) -> tuple[np.ndarray, float]:
    """Where a braking arm comes to rest, q + v|v| / (2 a_max) inside the position limits,
    and a time to get there [s] inside the velocity and acceleration limits (≥ 0.1 s)."""
    from flexarm_nodes.offline.plan_request import minimum_duration

    q, v = np.asarray(q, float), np.asarray(v, float)
    q_stop = np.clip(q + v * np.abs(v) / (2.0 * limits.acceleration_max),
                     limits.position_min, limits.position_max)
    return q_stop, max(0.1, 1.5 * minimum_duration(q, q_stop, limits))


class ExecuteSession:
    """One execution over DDS (module docstring). `say(text)` prints progress lines."""

    def __init__(self, plan: PlannedTrajectory, limits: JointLimits, gauges, opts:
                 ExecuteOptions, say=print) -> None:
        self.plan, self.limits, self.opts, self.say = plan, limits, opts, say
        self.gauges = tuple(gauges)
        self.names = tuple(plan.trajectory.joint_names)
        self.q = self.v = None
        self.stamp_ns = -1
        self.js_wall = -math.inf
        self.js_names: tuple[str, ...] = ()
        self.controller_seen = False
        self.controller_heard_plant = False
        self.answer: str | None = None
        self.listening_since = math.inf
        self.watch: SettleWatch | None = None
        self.stop: list[int] = []
        self.sent = False

    # ---------------------------------------------------------------- callbacks
    def _on_joint_states(self, data: bytes) -> None:
        from flexarm_msgs_py.cdr import decode_joint_state
        from flexarm_msgs_py.convert import read_joint_field, stamp_to_ns
        from flexarm_msgs_py.errors import ContractError

        try:
            msg = decode_joint_state(data, 'joint_states')
        except ContractError:
            return
        self.js_names = tuple(msg.name)
        try:
            q = read_joint_field(msg, 'position', self.names, what='joint_states.position')
            v = read_joint_field(msg, 'velocity', self.names, what='joint_states.velocity')
        except ContractError:
            return
        self.q, self.v = q, v
        self.stamp_ns = max(self.stamp_ns, stamp_to_ns(msg.header.stamp))
        self.js_wall = time.monotonic()

    def _on_strain(self, data: bytes) -> None:
        from flexarm_msgs_py.cdr import decode_joint_state
        from flexarm_msgs_py.convert import read_joint_field, stamp_to_ns
        from flexarm_msgs_py.errors import ContractError

        if self.watch is None:
            return
        try:
            msg = decode_joint_state(data, 'strain')
            x = read_joint_field(msg, 'position', self.gauges, what='strain')
        except ContractError:
            return
        self.watch.add(stamp_to_ns(msg.header.stamp) * 1e-9, x)

    def _on_status(self, msg) -> None:
        from flexarm_msgs_py.convert import read_status, stamp_to_ns

        for e in read_status(msg):
            if e.name != CONTROLLER:
                continue
            self.controller_seen = True
            # stamped with the newest joint state it heard (0 before any: it would reject a
            # trajectory, not knowing where the arm is)
            if stamp_to_ns(msg.header.stamp) > 0:
                self.controller_heard_plant = True
            if time.monotonic() >= self.listening_since and self.answer is None and (
                    e.message.startswith('trajectory accepted')
                    or e.message.startswith('trajectory rejected')):
                self.answer = e.message

    # ---------------------------------------------------------------- run
    def run(self) -> int:
        import rclpy
        from rclpy.experimental import EventsExecutor
        from rclpy.signals import SignalHandlerOptions

        from flexarm_msgs_py.qos import topic_qos
        from flexarm_msgs_py.topics import topic

        ctx = rclpy.Context()
        rclpy.init(context=ctx, args=['flexarm-execute'],
                   signal_handler_options=SignalHandlerOptions.NO)
        node = rclpy.create_node('flexarm_execute', namespace=self.opts.namespace, context=ctx)
        executor = EventsExecutor(context=ctx)
        previous = signal.signal(signal.SIGINT, lambda signum, _f: self.stop.append(signum))
        group = None
        try:
            # the 500 Hz streams as CDR bytes (flexarm_msgs_py/cdr.py): rclpy's message
            # objects cost more than one spin per sample and the client fell behind
            for key, cb, raw in (('joint_states', self._on_joint_states, True),
                                 ('strain', self._on_strain, True),
                                 ('status', self._on_status, False)):
                spec = topic(key)
                node.create_subscription(spec.msg_class(), spec.name, cb, topic_qos(key),
                                         raw=raw)
            tc = topic('trajectory_command')
            self.pub = node.create_publisher(tc.msg_class(), tc.name,
                                             topic_qos('trajectory_command'))
            executor.add_node(node)      # after creating every entity
            self.node, self.executor = node, executor
            if self.opts.record is not None:
                group = self._start_recorder()
            return self._follow()
        except Outcome as out:
            print(out.text, file=sys.stdout if out.code == 0 else sys.stderr, flush=True)
            return out.code
        finally:
            signal.signal(signal.SIGINT, previous)
            if group is not None:
                codes = group.stop()
                rc = codes.get('recorder')
                if rc in (0, -2, -15, 130, 143, None):
                    self.say(f'recorded: {self.opts.record}')
                    shutil.rmtree(group.log_dir, ignore_errors=True)
                else:
                    print(f'flexarm execute: the recorder exited with code {rc} '
                          f'(log {group.log_dir})', file=sys.stderr)
            executor.shutdown()
            node.destroy_node()
            if ctx.ok():
                rclpy.shutdown(context=ctx)

    def _spin(self) -> None:
        self.executor.spin_once(timeout_sec=SPIN_S)

    def _start_recorder(self):
        from flexarm_nodes.runtime.launcher import ProcessGroup, node_argv

        out = self.opts.record
        group = ProcessGroup(log_dir=tempfile.mkdtemp(prefix='flexarm_execute_'))
        params = {'out': str(out), 'use_sim_time': bool(self.opts.record_sim_time)}
        child = group.start('recorder', node_argv('recorder', params, self.opts.namespace))
        self.say(f'recording to {out} (recorder pid {child.proc.pid})')
        self.recorder_group = group
        return group

    def _missing(self) -> str:
        """What the execution still waits for ('' when everything is there)."""
        from flexarm_msgs_py.topics import topic

        ns = self.opts.namespace.rstrip('/')
        if self.stamp_ns < 0:
            if self.js_names:
                raise Outcome(2, f'flexarm execute: joint_states on {ns}/joint_states name '
                                 f'{list(self.js_names)}, the file is for '
                                 f'{self.plan.robot} ({", ".join(self.names)}): nothing sent')
            return f'joint_states on {ns}/joint_states'
        if not self.controller_seen or self.pub.get_subscription_count() == 0:
            return f'{CONTROLLER} reading {ns}/trajectory_command'
        if not self.controller_heard_plant:
            return f'{CONTROLLER} hearing {ns}/joint_states'
        if self.opts.record is not None:
            child = self.recorder_group.children[0]
            if child.proc.poll() is not None:
                raise Outcome(1, f'flexarm execute: the recorder exited with code '
                                 f'{child.proc.returncode} (log {child.log})')
            for key in ('trajectory_command', 'status', 'joint_states', 'strain'):
                name = self.node.resolve_topic_name(topic(key).name)
                if not any(i.node_name == 'recorder'
                           for i in self.node.get_subscriptions_info_by_topic(name)):
                    return f'recorder reading {name}'
        return ''

    def _interrupted(self, phase: str) -> None:
        if not self.stop:
            return
        if phase == 'before':
            raise Outcome(130, 'flexarm execute: interrupted: nothing sent, nothing moved')
        if phase == 'after':
            raise Outcome(130, 'flexarm execute: interrupted after the move: the controller '
                               'holds the goal')
        self._send_hold()

    def _send_hold(self) -> None:
        from flexarm_msgs_py.convert import make_joint_trajectory

        q_stop, tau = stop_point(self.q, self.v, self.limits)
        n = len(self.names)
        hold = Trajectory(self.names, np.array([tau]), q_stop[None, :], np.zeros((1, n)),
                          np.zeros((1, n)))
        self.answer, self.listening_since = None, time.monotonic()
        self.pub.publish(make_joint_trajectory(hold))
        deadline = time.monotonic() + HOLD_ANSWER_S
        while self.answer is None and time.monotonic() < deadline:
            self._spin()
        where = ', '.join(f'{j} = {v:.4f}' for j, v in zip(self.names, q_stop))
        if self.answer is not None and self.answer.startswith('trajectory rejected'):
            raise Outcome(130, f'flexarm execute: interrupted: the hold at {where} rad was '
                               f'rejected ({self.answer}); the move goes on')
        raise Outcome(130, f'flexarm execute: interrupted: hold sent, the arm stops at '
                           f'{where} rad')

    def _follow(self) -> int:
        from flexarm_msgs_py.convert import make_joint_trajectory

        o = self.opts
        deadline = time.monotonic() + o.discovery_timeout
        while (missing := self._missing()):
            self._interrupted('before')
            if time.monotonic() > deadline:
                raise Outcome(1, f'flexarm execute: no {missing} within '
                                 f'{o.discovery_timeout:g} s (are plant_sim and '
                                 f'{CONTROLLER} running, in this ROS_DOMAIN_ID?)')
            self._spin()
        err = np.abs(self.q - self.plan.start)
        if np.any(err > o.start_tolerance):
            j = int(np.argmax(err))
            raise Outcome(2, f'flexarm execute: the arm is at {self.names[j]} = '
                             f'{self.q[j]:.4f} rad but the trajectory starts at '
                             f'{self.plan.start[j]:.4f} rad (tolerance {o.start_tolerance:g} '
                             'rad): nothing sent; plan from where the arm is')
        T = self.plan.duration
        t_start_ns = self.stamp_ns + int(round(o.lead * 1e9))
        t_end = t_start_ns * 1e-9 + T
        msg = make_joint_trajectory(self.plan.trajectory, stamp_ns=t_start_ns)
        self.listening_since = time.monotonic()
        sent_at = -math.inf
        while self.answer is None:
            self._interrupted('before' if not self.sent else 'moving')
            self._stalled()
            if self.stamp_ns >= t_start_ns - int(0.1e9):
                raise Outcome(1, f'flexarm execute: {CONTROLLER} did not answer the '
                                 f'trajectory within {o.lead:g} s (plant time); check its '
                                 'status')
            if time.monotonic() - sent_at >= RESEND_S:
                self.pub.publish(msg)
                self.sent = True
                sent_at = time.monotonic()
            self._spin()
        if self.answer.startswith('trajectory rejected'):
            raise Outcome(2, f'flexarm execute: {CONTROLLER}: {self.answer} (nothing moved)')
        self.say(f'{CONTROLLER}: {self.answer}; starting in {o.lead:g} s')
        self._move(t_start_ns * 1e-9, t_end)
        return self._settle(t_end)

    def _move(self, t_start: float, t_end: float) -> None:
        from flexarm_nodes.cli.progress_bar import ProgressBar

        T = t_end - t_start
        bar = ProgressBar(100, 'move')
        if self.gauges:
            self.watch = SettleWatch(self.gauges, t_end, self.opts.threshold,
                                     self.opts.hold)
        shown = None
        while self.stamp_ns * 1e-9 < t_end:
            self._interrupted('moving')
            self._stalled()
            t = self.stamp_ns * 1e-9 - t_start
            note = f'{max(t, 0.0):.2f} / {T:.2f} s'
            if note != shown:            # redraw at most every 10 ms of plant time
                bar.update(int(100 * min(max(t / T, 0.0), 1.0)), note)
                shown = note
            self._spin()
        bar.update(100, f'{T:.2f} / {T:.2f} s')
        bar.close()

    def _stalled(self) -> None:
        if time.monotonic() - self.js_wall > STALL_S:
            raise Outcome(1, f'flexarm execute: no joint_states for {STALL_S:g} s (did '
                             'plant_sim stop?)')

    def _settle(self, t_end: float) -> int:
        o = self.opts
        w = self.watch
        if w is None:
            self.say('no strain gauges on this robot: settling not measured')
            self.say('final position: ' + self._where())
            return 0
        while not w.settled and self.stamp_ns * 1e-9 < t_end + o.settle_timeout:
            self._interrupted('after')
            self._stalled()
            self._spin()
        r = w.result()
        where = self._where()
        peak = (f'residual peak {r.residual_peak:.2f} µε ({r.peak_gauge}, after the move, '
                'about the final strain)')
        if r.settling_time is None:
            self.say(f'not settled within {o.settle_timeout:g} s after the move '
                     f'(|strain − offset| < {o.threshold:g} µε for {o.hold:g} s); {peak}')
            self.say(f'final position: {where}')
            return 1
        self.say(f'settling time {r.settling_time:.2f} s after the move (|strain − offset| '
                 f'< {o.threshold:g} µε, {r.settling_gauge}); {peak}')
        self.say(f'final position: {where}')
        return 0

    def _where(self) -> str:
        err = self.q - self.plan.goal
        return ', '.join(f'{j} {q:.4f} rad (goal {g:.4f}, error {e * 1e3:+.1f} mrad)'
                         for j, q, g, e in zip(self.names, self.q, self.plan.goal, err))
