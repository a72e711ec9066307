"""Safety tests as a user runs flexarm: tudora3 in `realtime`, every node its own process
started in any order, an independent observer (the test process) watching joint_states.

`arm` gives an :class:`Arm`: start/kill/restart nodes by name, send goals the way `flexarm
goal` does (resent until the planner's status acknowledges the goal id), and measure what the
arm did between two marks: peak joint speed, displacement, time to come to rest.
"""
from __future__ import annotations

import os
import signal
import time
from dataclasses import dataclass

import numpy as np
import pytest

from flexarm_msgs_py import convert as cv
from flexarm_msgs_py.qos import topic_qos
from flexarm_msgs_py.topics import topic
from flexarm_nodes.runtime.launcher import node_argv
from test.integration.conftest import spin_until

Q0 = [-1.5708, -0.7854, 1.5708]          # [EAMPC] experiment 2's start
PLANNER_SPEED = 0.5                       # rad/s, tudora3's planner limit
PHYSICAL_SPEED = 2.0                      # rad/s, tudora3's joint velocity limit
SPEED_MARGIN = 0.5                        # rad/s above the planner's limit (damping ξ, ringing)
REST_SPEED = 0.05                         # rad/s: "at rest" (the links' ringing included)
WALL_CAP_S = 240.0                        # wall seconds any wait may take on a loaded host
GAINS = [0.0022, 0.0, 0.0, 0.0, 0.0, -0.0075]   # [EAMPC] Table 1 strain-feedback gains


def node_params(q0=Q0) -> dict[str, dict]:
    return {
        'plant_sim': dict(robot='tudora3', clock_mode='realtime', initial_q=list(q0),
                          marker_rate=0.0),
        'velocity_controller': dict(robot='tudora3'),
        'vibration_damping': dict(robot='tudora3', law='strain_feedback', strain_gains=GAINS),
        'mpc_planner': dict(robot='tudora3'),
    }


@dataclass
class Window:
    """What the arm did between two marks (wall times of the observer)."""

    t: np.ndarray          # sim time [s]
    q: np.ndarray          # (n, 3) [rad]
    v: np.ndarray          # (n, 3) [rad/s]

    @property
    def peak_speed(self) -> float:
        return float(np.max(np.abs(self.v))) if self.v.size else 0.0

    def peak_text(self) -> str:
        """Where the peak speed happened (for assertion messages)."""
        if not self.v.size:
            return 'no samples'
        k = int(np.argmax(np.max(np.abs(self.v), axis=1)))
        return (f'peak {np.round(self.v[k], 3).tolist()} rad/s at sim '
                f'+{self.t[k] - self.t[0]:.3f} s (q {np.round(self.q[k], 3).tolist()})')

    @property
    def displacement(self) -> float:
        return float(np.max(np.abs(self.q - self.q[0]))) if self.q.size else 0.0

    def time_to_rest(self, hold_s: float = 0.3) -> float:
        """Sim seconds from the window's start until |v| < REST_SPEED for `hold_s` (inf if
        never)."""
        still = np.max(np.abs(self.v), axis=1) < REST_SPEED
        for i in range(len(self.t)):
            if still[i] and self.t[-1] - self.t[i] >= hold_s:
                j = np.searchsorted(self.t, self.t[i] + hold_s)
                if still[i:j + 1].all():
                    return float(self.t[i] - self.t[0])
        return float('inf')


class Arm:
    """A realtime tudora3 graph and its observer (module docstring)."""

    def __init__(self, procs, ctx, params: dict[str, dict]) -> None:
        import rclpy
        from rclpy.experimental import EventsExecutor

        self.procs, self.params = procs, params
        # a lean observer: joint_states, motor_effort stamps and status only, so the test
        # process keeps up with 500 Hz on a loaded machine (a lagging observer would
        # misplace its marks)
        self.node = rclpy.create_node('safety_observer', namespace='/flexarm', context=ctx)
        self.samples: list[tuple[float, float, np.ndarray, np.ndarray]] = []
        self.effort_stamps: list[float] = []
        self.status: list = []
        for key, cb in (('joint_states', self._on_joint_states),
                        ('motor_effort', self._on_effort), ('status', self.status.append)):
            spec = topic(key)
            self.node.create_subscription(spec.msg_class(), spec.name, cb, topic_qos(key))
        self.goal_pub = self.node.create_publisher(topic('goal').msg_class(),
                                                   topic('goal').name, topic_qos('goal'))
        self.executor = EventsExecutor(context=ctx)
        self.executor.add_node(self.node)
        self.children: dict[str, object] = {}
        self._serial = 0

    def _on_joint_states(self, msg) -> None:
        self.samples.append((time.monotonic(), cv.stamp_to_ns(msg.header.stamp) * 1e-9,
                             np.array(msg.position), np.array(msg.velocity)))

    def _on_effort(self, msg) -> None:
        self.effort_stamps.append(cv.stamp_to_ns(msg.header.stamp) * 1e-9)

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()

    # ------------------------------------------------------------ nodes
    def start(self, *names: str, **overrides) -> None:
        for name in names:
            params = {**self.params[name], **overrides.get(name, {})}
            tag = f'{name}-{sum(1 for c in self.procs.children if c.name.startswith(name))}'
            self.children[name] = self.procs.start(tag, node_argv(name, params))

    def kill(self, name: str, sig: int = signal.SIGKILL) -> None:
        child = self.children.pop(name)
        os.kill(child.proc.pid, sig)
        child.proc.wait(timeout=10)

    def alive(self, name: str) -> bool:
        c = self.children.get(name)
        return c is not None and c.proc.poll() is None

    # ------------------------------------------------------------ observing
    def mark(self) -> float:
        return time.monotonic()

    def window(self, start: float, end: float | None = None) -> Window:
        rows = [s for s in self.samples if s[0] >= start and (end is None or s[0] <= end)]
        if not rows:
            return Window(np.zeros(0), np.zeros((0, 3)), np.zeros((0, 3)))
        return Window(np.array([r[1] for r in rows]), np.array([r[2] for r in rows]),
                      np.array([r[3] for r in rows]))

    def row(self, case: str, w: Window, recovered: str = 'yes') -> None:
        """Print one row of the reliability table (docs/safety.md is built from these:
        `pytest -s test/integration/safety | grep '^| '`)."""
        rest = w.time_to_rest()
        rest_text = f'{rest:.2f} s' if np.isfinite(rest) else 'moving on (not stopped)'
        print(f'\n| {case} | {w.peak_speed:.2f} / {PHYSICAL_SPEED:g} rad/s '
              f'(planner {PLANNER_SPEED:g}) | {rest_text} | {recovered} |')

    def q(self) -> np.ndarray:
        return self.samples[-1][2]

    def wait(self, cond, timeout: float) -> bool:
        """Spin (finite timeouts) until cond() or the deadline; returns cond()."""
        return spin_until(self.executor, cond, timeout)

    def watch(self, seconds: float) -> None:
        self.wait(lambda: False, seconds)

    def sim_now(self) -> float:
        return self.samples[-1][1] if self.samples else 0.0

    def wait_sim(self, cond, sim_s: float) -> bool:
        """Spin until cond() or until sim time advanced by `sim_s` (a realtime plant slows its
        sim time on a loaded host, so waits are in sim seconds; WALL_CAP_S bounds them)."""
        start = self.sim_now()
        return self.wait(lambda: cond() or (self.samples and self.sim_now() - start >= sim_s),
                         WALL_CAP_S) and cond()

    def wait_samples(self, n: int = 100, timeout: float = WALL_CAP_S) -> None:
        k = len(self.samples)
        assert self.wait(lambda: len(self.samples) >= k + n, timeout), 'no joint_states'

    def wait_rest(self, sim_s: float = 10.0) -> bool:
        def resting():             # still for the last 0.4 s of sim time
            if not self.samples:
                return False
            recent = [s for s in self.samples[-1000:] if s[1] >= self.samples[-1][1] - 0.4]
            return len(recent) > 20 and max(np.max(np.abs(s[3])) for s in recent) < REST_SPEED
        return self.wait_sim(resting, sim_s)

    # ------------------------------------------------------------ goals
    def planner_status(self) -> list[dict]:
        out = []
        for msg in self.status:
            for e in cv.read_status(msg):
                if e.name == 'mpc_planner':
                    out.append(e.values)
        return out

    def reported(self, node: str, text: str) -> bool:
        """Did `node`'s latest status message contain `text`?"""
        for msg in reversed(self.status[-50:]):
            for e in cv.read_status(msg):
                if e.name == node:
                    return text in e.message
        return False

    def send_goal(self, q, timeout: float = 60.0) -> str:
        """Publish a goal until the planner acknowledges its id (as `flexarm goal` does)."""
        self._serial += 1
        gid = f'safety-{os.getpid()}-{self._serial}'
        msg = cv.make_joint_state([], 0, position=list(q))
        msg.header.frame_id = gid
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            self.goal_pub.publish(msg)
            if self.wait(lambda: any(v.get('goal_id') == gid for v in self.planner_status()),
                         0.5):
                return gid
        raise AssertionError(f'planner never acknowledged goal {list(q)}')

    def wait_reached(self, q, tol: float = 0.02, sim_s: float = 40.0) -> bool:
        return self.wait_sim(lambda: bool(self.samples) and
                             float(np.max(np.abs(self.q() - np.asarray(q)))) <= tol, sim_s)


@pytest.fixture
def arm(procs, ros_context):
    a = Arm(procs, ros_context, node_params())
    try:
        yield a
    finally:
        procs.stop()          # node processes first, then the observer's participant
        a.close()
