"""The soak bench's harness (a sibling module of bench/soak.py): the realtime tudora3 graph as
node processes, and an independent observer process-side (joint_states, status; goals and
disturbance pulses out).

The observer is lean so it keeps up with 500 Hz on a loaded machine: per joint_states sample it
keeps the latest q, the running peak |q̇| (whole run and current window) and a short history
for "at rest"; nothing grows with the run's length except an optional trace file.
"""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from collections import deque
from pathlib import Path

from flexarm_nodes.runtime.launcher import Child, ProcessGroup, node_argv

ROBOT = 'tudora3'
Q0 = (-1.5708, -0.7854, 1.5708)                        # [EAMPC] experiment 2's start
GAINS = [0.0022, 0.0, 0.0, 0.0, 0.0, -0.0075]          # [EAMPC] Table 1 strain-feedback gains
NODES = ('plant_sim', 'velocity_controller', 'vibration_damping', 'mpc_planner')
REST_SPEED = 0.02                                      # rad/s: "at rest"
HOG_CODE = 'while True: pass'


class TimeLimit(Exception):
    """The bench's own --time-limit passed."""


def node_params(q0=Q0, damping_law: str = 'strain_feedback') -> dict[str, dict]:
    damping = dict(robot=ROBOT, law=damping_law)
    if damping_law == 'strain_feedback':
        damping['strain_gains'] = [float(g) for g in GAINS]
    return {
        'plant_sim': dict(robot=ROBOT, clock_mode='realtime', initial_q=[float(v) for v in q0],
                          marker_rate=0.0),
        'velocity_controller': dict(robot=ROBOT),
        'vibration_damping': damping,
        'mpc_planner': dict(robot=ROBOT),
    }


def physical_velocity_limits(robot: str = ROBOT) -> list[float]:
    """Each joint's physical `limits.velocity` [rad/s], read from the robot file."""
    from flexarm_nodes.models.finite_segment_spec import parse_arm
    from flexarm_nodes.models.spec import load_robot_fields

    fields, _ = load_robot_fields(robot)
    return [j.velocity_limit for j in parse_arm(fields).joints]


def rss_mb(pid: int) -> float | None:
    """Resident set size of a live process [MB] (None if it is gone)."""
    try:
        for line in Path(f'/proc/{pid}/status').read_text().splitlines():
            if line.startswith('VmRSS:'):
                return int(line.split()[1]) / 1024.0
    except (OSError, ValueError, IndexError):
        return None
    return None


class Graph:
    """The node processes: start, SIGKILL, restart by name; CPU hogs. Every process is started
    through one ProcessGroup and stopped with it (`stop`)."""

    def __init__(self, log_dir: Path, params: dict[str, dict]) -> None:
        self.group = ProcessGroup(log_dir=log_dir)
        self.params = params
        self.current: dict[str, Child] = {}
        self.starts: dict[str, int] = {}

    def start(self, name: str) -> Child:
        k = self.starts.get(name, 0)
        self.starts[name] = k + 1
        child = self.group.start(f'{name}-{k}', node_argv(name, self.params[name]))
        self.current[name] = child
        return child

    def kill(self, name: str) -> None:
        child = self.current.pop(name)
        os.kill(child.proc.pid, signal.SIGKILL)
        child.proc.wait(timeout=10)

    def alive(self, name: str) -> bool:
        c = self.current.get(name)
        return c is not None and c.proc.poll() is None

    def dead(self) -> list[str]:
        return [n for n in self.current if not self.alive(n)]

    def pids(self) -> dict[str, int]:
        return {n: c.proc.pid for n, c in self.current.items()}

    def start_hogs(self, n: int) -> list[Child]:
        return [self.group.start(f'hog-{len(self.group.children)}',
                                 [sys.executable, '-c', HOG_CODE], capture=False)
                for _ in range(n)]

    @staticmethod
    def kill_hogs(hogs: list[Child]) -> None:
        for h in hogs:
            try:
                os.kill(h.proc.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            try:
                h.proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                pass

    def stop(self) -> dict[str, int]:
        """Stop every process started here; returns their exit codes by log name."""
        return self.group.stop()


class Observer:
    """The bench's own ROS participant (module docstring). `deadline` (monotonic) bounds every
    wait; past it a wait raises TimeLimit."""

    # streams `record` can add to the trace (key -> JointState field)
    RECORDABLE = {'motor_effort': 'effort', 'velocity_reference': 'velocity',
                  'damping_velocity': 'velocity', 'strain': 'position'}

    def __init__(self, ctx, deadline: float, out: Path | None = None,
                 record: tuple[str, ...] = ()) -> None:
        import rclpy
        from rclpy.experimental import EventsExecutor

        from flexarm_msgs_py.qos import topic_qos
        from flexarm_msgs_py.topics import topic

        self.deadline = deadline
        self.node = rclpy.create_node('soak_observer', namespace='/flexarm', context=ctx)
        self.n = 0
        self.t_sim = 0.0
        self.q: list[float] = []
        self.t0_sim: float | None = None        # first joint_states stamp [s]
        self.phase = 'start-up'                 # what the bench is doing (set by the bench)
        self.run_peak = (0.0, -1, 0.0, '')      # (|q̇| [rad/s], joint index, t_sim [s], phase)
        self.window_peak = (0.0, 0.0)           # (|q̇| [rad/s], t_sim [s])
        self.recent: deque[tuple[float, float]] = deque(maxlen=2000)  # (t_sim, max |q̇|)
        self.acked: set[str] = set()
        self.planner_events: list[dict] = []
        self.plant_status: dict[str, str] = {}
        self._files = []
        self._trace = self._open(out, 'joint_trace.csv', 't_sim,q1,q2,q3,v1,v2,v3')
        self._status_log = self._open(out, 'status.jsonl', None)
        self._streams = self._open(out, 'streams.csv', 'wall,t_sim,topic,values') \
            if record else None
        for key, cb in (('joint_states', self._on_joint_states), ('status', self._on_status)):
            spec = topic(key)
            self.node.create_subscription(spec.msg_class(), spec.name, cb, topic_qos(key))
        for key in record:
            spec = topic(key)
            self.node.create_subscription(spec.msg_class(), spec.name,
                                          self._stream_writer(key), topic_qos(key))
        self.goal_pub = self.node.create_publisher(topic('goal').msg_class(),
                                                   topic('goal').name, topic_qos('goal'))
        self.wrench_pub = self.node.create_publisher(topic('disturbance').msg_class(),
                                                     topic('disturbance').name,
                                                     topic_qos('disturbance'))
        self.executor = EventsExecutor(context=ctx)
        self.executor.add_node(self.node)
        self._serial = 0

    def _open(self, out: Path | None, name: str, header: str | None):
        if out is None:
            return None
        f = open(out / name, 'w')  # noqa: SIM115 - closed in close()
        if header:
            f.write(header + '\n')
        self._files.append(f)
        return f

    def _stream_writer(self, key: str):
        fld = self.RECORDABLE[key]

        def write(msg) -> None:
            st = msg.header.stamp
            t = st.sec + st.nanosec * 1e-9 - (self.t0_sim or 0.0)
            vals = ' '.join(f'{x:.5g}' for x in getattr(msg, fld))
            self._streams.write(f'{time.monotonic():.4f},{t:.4f},{key},{vals}\n')
        return write

    # ------------------------------------------------------------ callbacks (keep lean)
    def _on_joint_states(self, msg) -> None:
        st = msg.header.stamp
        t = st.sec + st.nanosec * 1e-9
        if self.t0_sim is None:
            self.t0_sim = t
        t -= self.t0_sim
        v = msg.velocity
        speeds = [abs(x) for x in v]
        peak = max(speeds) if speeds else 0.0
        self.n += 1
        self.t_sim = t
        self.q = list(msg.position)
        self.recent.append((t, peak))
        if peak > self.window_peak[0]:
            self.window_peak = (peak, t)
        if peak > self.run_peak[0]:
            self.run_peak = (peak, speeds.index(peak), t, self.phase)
        if self._trace:
            self._trace.write(f'{t:.4f},' + ','.join(f'{x:.5f}' for x in (*self.q, *v))
                              + '\n')

    def _on_status(self, msg) -> None:
        from flexarm_msgs_py.convert import read_status

        entries = read_status(msg)
        if self._status_log:
            import json

            for e in entries:
                self._status_log.write(json.dumps({
                    'wall': round(time.monotonic(), 4), 't_sim': round(self.t_sim, 4),
                    'name': e.name, 'level': int(e.level), 'message': e.message,
                    **e.values}) + '\n')
        for e in entries:
            if e.name == 'mpc_planner':
                gid = e.values.get('goal_id')
                if gid:
                    self.acked.add(gid)
                if e.values.get('event'):
                    self.planner_events.append({'wall': time.monotonic(), **e.values})
            elif e.name == 'plant_sim':
                self.plant_status = dict(e.values)

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()
        for f in self._files:
            f.close()

    # ------------------------------------------------------------ waiting
    def wait(self, cond, timeout: float) -> bool:
        """Spin until cond() or `timeout` s; returns cond(). Raises TimeLimit past the bench's
        deadline."""
        end = time.monotonic() + timeout
        while True:
            if cond():
                return True
            now = time.monotonic()
            if now >= self.deadline:
                raise TimeLimit
            if now >= end:
                return bool(cond())
            self.executor.spin_once(timeout_sec=0.02)

    def watch(self, seconds: float) -> None:
        self.wait(lambda: False, seconds)

    def distance(self, q) -> float:
        if not self.q:
            return float('inf')
        return max(abs(a - b) for a, b in zip(self.q, q))

    def resting(self, hold_s: float = 0.4) -> bool:
        """|q̇| < REST_SPEED over the last `hold_s` of sim time."""
        if len(self.recent) < 20:
            return False
        t_end = self.recent[-1][0]
        window = [p for t, p in self.recent if t >= t_end - hold_s]
        return len(window) > 20 and max(window) < REST_SPEED

    # ------------------------------------------------------------ commands
    def send_goal(self, q, tag: str, timeout: float = 60.0) -> str | None:
        """Publish a goal until the planner acknowledges its id (as `flexarm goal` does);
        returns the id, or None if it was never acknowledged within `timeout`."""
        from flexarm_msgs_py import convert as cv

        self._serial += 1
        gid = f'soak-{os.getpid()}-{tag}-{self._serial}'
        msg = cv.make_joint_state([], 0, position=[float(v) for v in q])
        msg.header.frame_id = gid
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            self.goal_pub.publish(msg)
            if self.wait(lambda: gid in self.acked, 0.5):
                return gid
        return None

    def pulse(self, link: str, force) -> bool:
        """One disturbance pulse (the plant's disturbance_duration) on `link`, world-frame
        force [N]; False if no plant subscribes to `disturbance` within 5 s."""
        import numpy as np

        from flexarm_msgs_py import convert as cv
        from flexarm_msgs_py.values import Wrench

        if not self.wait(lambda: self.wrench_pub.get_subscription_count() > 0, 5.0):
            return False
        self.wrench_pub.publish(cv.make_wrench(Wrench(link, np.asarray(force, dtype=float),
                                                      np.zeros(3))))
        return True
