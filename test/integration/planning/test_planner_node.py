"""mpc_planner over real DDS: lockstep loop with an ideal velocity-tracking arm in the test.

The test process plays the plant + inner cascade of [EAMPC]'s assumption (q ← q + Δt μ,
joint velocity = μ): it publishes joint_states stamped t_k = kΔt, waits for
velocity_reference stamped t_k (resending t_k meanwhile, as plant_sim does for a late
joiner), integrates.
"""
from __future__ import annotations

import sys
import time

import numpy as np
import pytest

from flexarm_nodes.runtime.launcher import node_argv

pytestmark = pytest.mark.ros
DT = 0.05
NAMES = ('joint1', 'joint2', 'joint3')


class IdealArm:
    """Test-side arm: joint_states out, velocity_reference in, status collected."""

    def __init__(self, ctx, q0) -> None:
        from rclpy.experimental import EventsExecutor
        from rclpy.node import Node

        from flexarm_msgs_py.convert import read_joint_field, read_status, stamp_to_ns
        from flexarm_msgs_py.qos import topic_qos
        from flexarm_msgs_py.topics import topic

        self.node = Node('ideal_arm', namespace='/flexarm', context=ctx)
        self.ex = EventsExecutor(context=ctx)
        self.q = np.asarray(q0, float)
        self.v = np.zeros(3)
        self.k = 0
        self.refs: dict[int, np.ndarray] = {}
        self.status: list[dict] = []
        self.events: list[dict] = []

        def on_ref(msg):
            self.refs[stamp_to_ns(msg.header.stamp)] = read_joint_field(msg, 'velocity', NAMES)

        def on_status(msg):
            for e in read_status(msg):
                if e.name == 'mpc_planner':
                    (self.events if 'event' in e.values else self.status).append(
                        dict(e.values, message=e.message))

        def pub(key):
            return self.node.create_publisher(topic(key).msg_class(), topic(key).name,
                                              topic_qos(key))

        self.js_pub, self.goal_pub = pub('joint_states'), pub('goal')
        for key, cb in (('velocity_reference', on_ref), ('status', on_status)):
            self.node.create_subscription(topic(key).msg_class(), topic(key).name, cb,
                                          topic_qos(key))
        self.ex.add_node(self.node)  # after creating every entity

    def spin_until(self, cond, timeout: float = 20.0) -> bool:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if cond():
                return True
            self.ex.spin_once(timeout_sec=0.02)
        return cond()

    def wait_for_planner(self) -> None:
        ok = self.spin_until(lambda: self.js_pub.get_subscription_count() > 0 and
                             self.goal_pub.get_subscription_count() > 0, 90.0)
        assert ok, 'planner did not subscribe'

    def step(self, timeout: float = 10.0) -> np.ndarray:
        from flexarm_msgs_py.convert import make_joint_state

        stamp = int(round(self.k * DT * 1e9))
        msg = make_joint_state(NAMES, stamp, position=self.q, velocity=self.v)
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline and stamp not in self.refs:
            self.js_pub.publish(msg)
            self.spin_until(lambda: stamp in self.refs, 0.5)
        assert stamp in self.refs, f'no reference for {stamp}'
        u = self.refs[stamp]
        assert np.all(np.isfinite(u)) and np.all(np.abs(u) <= 0.5 + 1e-9)
        self.q = self.q + DT * u
        self.v = u
        self.k += 1
        return u

    def send_goal(self, positions, names=()) -> None:
        from flexarm_msgs_py.convert import make_joint_state

        self.goal_pub.publish(make_joint_state(list(names), 0, position=list(positions)))

    def close(self) -> None:
        self.ex.shutdown()
        self.node.destroy_node()


@pytest.fixture
def arm(procs, ros_context):
    procs.start('mpc_planner', node_argv('mpc_planner', params={'lockstep': True}))
    a = IdealArm(ros_context, [0.0, -0.5, 0.5])
    a.wait_for_planner()
    a.step()  # first tick: planner up and idle
    try:
        yield a
    finally:
        a.close()


def test_goal_is_reached(arm):
    arm.send_goal([0.4, -0.7, 0.8])
    assert arm.spin_until(lambda: any(e['event'] == 'accepted' for e in arm.events))
    for _ in range(200):
        arm.step()
        if arm.status and arm.status[-1]['state'] == 'reached':
            break
    assert arm.status[-1]['state'] == 'reached'
    np.testing.assert_allclose(arm.q, [0.4, -0.7, 0.8], atol=0.011)
    assert float(arm.status[-1]['f11']) == pytest.approx(abs(np.cos(arm.q[1])), abs=1e-3)


def test_every_rejected_goal_leaves_the_arm_at_rest(arm):
    bad = [([0.0, 0.0], ()), ([0.0, float('nan'), 0.0], ()), ([0.0, 1.5, 0.0], ()),
           ([0.1, 0.1, 0.1], ('joint1', 'joint2', 'elbow')), ([float('inf'), 0, 0], ())]
    q_start = arm.q.copy()
    for positions, names in bad:
        arm.send_goal(positions, names)
    assert arm.spin_until(lambda: len(arm.events) >= len(bad))
    assert [e['event'] for e in arm.events] == ['rejected'] * len(bad)
    assert all(e['reason'] and '\n' not in e['reason'] for e in arm.events)
    for _ in range(10):
        assert np.all(arm.step() == 0.0)
    np.testing.assert_array_equal(arm.q, q_start)
    assert arm.status[-1]['state'] == 'rejected'


def test_cancel_brings_the_arm_to_rest_smoothly(arm):
    arm.send_goal([2.5, -0.5, 0.5])
    assert arm.spin_until(lambda: any(e['event'] == 'accepted' for e in arm.events))
    for _ in range(30):
        u = arm.step()
    assert abs(u[0]) > 0.3                       # moving fast
    arm.send_goal([])                            # the cancel convention: empty goal
    assert arm.spin_until(lambda: any(e['event'] == 'cancelled' for e in arm.events))
    us = [arm.step() for _ in range(15)]
    du = np.diff(np.vstack([u] + us), axis=0) / DT
    assert np.all(np.abs(du) <= 1.0 + 1e-6)      # within the acceleration limit
    np.testing.assert_allclose(us[-1], 0.0, atol=1e-12)
    assert arm.status[-1]['state'] == 'idle'


def test_non_finite_joint_states_are_ignored_and_counted(arm):
    """NaN/Inf samples never reach the QP: they are counted on status, and the tick is
    planned from the next good sample."""
    from flexarm_msgs_py.convert import make_joint_state

    arm.send_goal([0.4, -0.7, 0.8])
    assert arm.spin_until(lambda: any(e['event'] == 'accepted' for e in arm.events))
    stamp = int(round(arm.k * DT * 1e9))
    for q, v in (([np.nan, -0.5, 0.5], [0.0] * 3), ([0.0, -0.5, 0.5], [0.0, np.inf, 0.0])):
        arm.js_pub.publish(make_joint_state(NAMES, stamp, position=q, velocity=v))
    u = arm.step()                                  # the good sample of the same tick
    assert np.all(np.isfinite(u))
    assert arm.spin_until(lambda: arm.status and
                          arm.status[-1]['ignored_joint_states'] == '2', 10), arm.status[-1]
    assert arm.status[-1]['state'] == 'moving'


def test_cli_goal_wait_reports_reached(arm, procs):
    cli = procs.start('cli', [sys.executable, '-m', 'flexarm_nodes.cli.main', 'goal',
                              '--deg', '10', '-30', '35', '--wait', '--timeout', '60'])
    # the CLI process needs a while to start: step only once its goal is accepted
    assert arm.spin_until(lambda: any(e['event'] == 'accepted' for e in arm.events)
                          or cli.proc.poll() is not None, 90), 'no goal from the CLI'
    for _ in range(600):
        if cli.proc.poll() is not None:
            break
        arm.step()
    assert cli.proc.wait(timeout=30) == 0, procs.log_text('cli')
    assert 'goal reached' in procs.log_text('cli')
    np.testing.assert_allclose(arm.q, np.radians([10, -30, 35]), atol=0.011)


def test_goal_survives_a_killed_planner_and_is_reached(procs, ros_context):
    """SIGKILL of mpc_planner mid-move, a new one started: `flexarm goal --wait` resends
    its goal to the new instance, which continues from the measured velocity (no bump:
    every command within Δt·a_max of the previous one, none above u_max) to the goal."""
    goal = [0.9, -0.6, 0.9]
    first = procs.start('mpc_planner', node_argv('mpc_planner', params={'lockstep': True}))
    arm = IdealArm(ros_context, [0.0, -0.5, 0.5])
    try:
        arm.wait_for_planner()
        us = [arm.step()]
        cli = procs.start('cli', [sys.executable, '-m', 'flexarm_nodes.cli.main', 'goal',
                                  *map(str, goal), '--wait', '--timeout', '180'])
        assert arm.spin_until(lambda: any(e['event'] == 'accepted' for e in arm.events)
                              or cli.proc.poll() is not None, 90), 'no goal from the CLI'
        for _ in range(30):                               # 1.5 s into the move
            us.append(arm.step())
        assert np.max(np.abs(us[-1])) > 0.3
        first.proc.kill()
        first.proc.wait(timeout=30)
        n_events = len(arm.events)
        procs.start('mpc_planner_2', node_argv('mpc_planner', params={'lockstep': True}))
        old = arm.status[-1]['instance']
        us.append(arm.step(timeout=120))                   # the new planner's first tick
        assert arm.spin_until(lambda: any(st['instance'] != old for st in arm.status), 30)
        new = [st for st in arm.status if st['instance'] != old]
        # the restarted planner has lost the goal: its first status names no goal, or the
        # CLI's resend already (a new id: the CLI resends on the restart or on 3 s of silence)
        first_id = next(e['goal_id'] for e in arm.events if e['event'] == 'accepted')
        assert new[0]['goal_id'] != first_id, new[0]
        assert arm.spin_until(lambda: any(e['event'] == 'accepted'
                                          for e in arm.events[n_events:]), 60), \
            'the CLI did not resend its goal'
        for _ in range(600):
            if cli.proc.poll() is not None:
                break
            us.append(arm.step())
        assert cli.proc.wait(timeout=30) == 0, procs.log_text('cli')
    finally:
        arm.close()
    log = procs.log_text('cli')
    assert 'resending' in log and 'goal reached' in log
    np.testing.assert_allclose(arm.q, goal, atol=0.011)
    u = np.array(us)
    assert np.all(np.abs(u) <= 0.5 + 1e-9)                      # u_max
    assert np.all(np.abs(np.diff(u, axis=0)) <= DT * 1.0 + 1e-9)  # a_max, across the restart


def test_timer_mode_commands_nothing_before_the_first_goal(procs, ros_context):
    """Report 1 over DDS: a planner on its timer (the realtime setup) with an arm at rest
    publishes status but no velocity_reference until a goal arrives; then it commands."""
    from flexarm_msgs_py.convert import make_joint_state

    procs.start('mpc_planner', node_argv('mpc_planner'))
    arm = IdealArm(ros_context, [-1.5708, -0.7854, 1.5708])
    try:
        arm.wait_for_planner()
        rng = np.random.default_rng(0)

        def streaming(cond, timeout):
            def tick():
                q = arm.q + rng.normal(0.0, 1e-4, 3)      # sensor noise, arm at rest
                arm.js_pub.publish(make_joint_state(NAMES, time.time_ns(), position=q,
                                                    velocity=rng.normal(0.0, 1e-3, 3)))
                return cond()
            return arm.spin_until(tick, timeout)

        assert streaming(lambda: len(arm.status) >= 40, 60), 'no planner status'
        assert arm.refs == {} and all(st['state'] == 'idle' for st in arm.status)
        arm.send_goal([-1.2, -0.7854, 1.5708])
        # (a cold first solve may overrun its Δt deadline on a loaded machine: safe command)
        assert streaming(lambda: any(u[0] > 0.0 for u in arm.refs.values()), 60), \
            'no command after the goal'
        first = arm.refs[min(arm.refs)]     # within Δt·a_max of the measured (noisy) rest
        assert np.all(np.abs(first) <= 0.05 + 0.01)
    finally:
        arm.close()
