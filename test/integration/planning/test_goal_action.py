"""The MoveToGoal action over real DDS: plant_sim, velocity_controller and mpc_planner in
lockstep, each its own process; `flexarm goal` as a subprocess is the action client, and the
test process sends topic goals and its own action goals (probe) and watches joint_states
and the planner's status."""
from __future__ import annotations

import signal
import sys

import numpy as np
import pytest

from flexarm_msgs_py import convert as cv
from flexarm_msgs_py.topics import action
from test.integration.planning.conftest import Q0, joints, sim_time

pytestmark = pytest.mark.ros
WALL_S = 240.0          # wall seconds any wait may take on a loaded host


def cli(procs, name, *argv):
    return procs.start(name, [sys.executable, '-m', 'flexarm_nodes.cli.main', 'goal',
                              *map(str, argv)])


def accepted(events, goal) -> bool:
    """The planner reported accepting `goal` (any path)."""
    text = ' '.join(f'{v:.6g}' for v in goal)
    return any(e['event'] == 'accepted' and e.get('goal') == text for e in events)


def test_cli_goal_is_reached_with_feedback_lines(stack, procs):
    probe, goal_pub, planner, events = stack
    goal = [0.3, -0.5, 0.6]
    c = cli(procs, 'cli', *goal, '--wait', '--timeout', WALL_S)
    assert probe.spin_until(lambda: c.proc.poll() is not None, WALL_S + 30), 'CLI hung'
    log = procs.log_text('cli')
    assert c.proc.returncode == 0, log
    lines = [ln for ln in log.splitlines() if ln.startswith('t=')]
    assert lines and all('distance' in ln and 'solve' in ln for ln in lines), log
    assert 'goal reached' in log
    q, _ = joints(probe)
    np.testing.assert_allclose(q, goal, atol=0.03)
    assert any(e['event'] == 'accepted' for e in events)      # the action goal, on status
    # the planner lives on through goals ending other ways (each end is logged)
    again = cli(procs, 'cli_2', *Q0, '--wait', '--timeout', WALL_S)
    assert probe.spin_until(lambda: accepted(events, Q0), 90), procs.log_text('cli_2')
    goal_pub.publish(cv.make_joint_state([], 0, position=goal))
    assert probe.spin_until(lambda: again.proc.poll() is not None, 60), 'not preempted'
    assert again.proc.returncode == 1 and 'on the goal topic' in procs.log_text('cli_2')
    assert next(c for c in procs.children if c.name == 'mpc').proc.poll() is None


def test_invalid_action_goal_is_aborted_with_its_reason_and_nothing_moves(stack):
    probe, _, planner, events = stack
    from rclpy.action import ActionClient

    spec = action('move_to_goal')
    cls = spec.action_class()
    client = ActionClient(probe.node, cls, spec.name)
    assert probe.spin_until(client.server_is_ready, 60)
    q_start, _ = joints(probe)
    results = []
    for positions in ([0.0, 1.5, 0.0], [0.0, 0.0], [0.0, float('nan'), 0.0]):
        sent = client.send_goal_async(cls.Goal(positions=positions))
        assert probe.spin_until(sent.done, 30)
        got = sent.result().get_result_async()
        assert probe.spin_until(got.done, 30)
        results.append(got.result())
    assert [r.result.error_code for r in results] == [cls.Result.INVALID_GOAL] * 3
    assert not any(r.result.reached for r in results)
    assert 'joint2 = 1.5 rad outside its limits' in results[0].result.message
    assert 'expected 3 joint positions, got 2' in results[1].result.message
    assert [e['event'] for e in events] == ['rejected'] * 3
    t_end = sim_time(probe) + 1.0
    assert probe.spin_until(lambda: sim_time(probe) >= t_end, 60)
    q, v = joints(probe)
    assert np.max(np.abs(q - q_start)) < 5e-3 and np.max(np.abs(v)) < 5e-3
    client.destroy()


def test_newest_goal_wins_between_action_and_topic(stack, procs):
    """Goal A (CLI 1), then goal B (CLI 2) preempts it, then a topic goal C preempts B;
    C is reached. A is a long move (2.8 rad of joint 1, ≈ 6 s of sim time) and B may take a
    minute to find the action server: on a loaded host a new process's discovery took more
    than the default 10 s, and A had finished before B arrived."""
    probe, goal_pub, planner, events = stack
    a, b, c = [2.8, -0.3, 0.4], [-1.0, -0.3, 0.4], [0.2, -0.4, 0.5]
    first = cli(procs, 'cli_a', *a, '--wait', '--timeout', WALL_S)
    assert probe.spin_until(lambda: accepted(events, a), 90), procs.log_text('cli_a')
    second = cli(procs, 'cli_b', *b, '--wait', '--timeout', WALL_S, '--discovery-timeout', 60)
    assert probe.spin_until(lambda: first.proc.poll() is not None, 120), 'A not preempted'
    assert first.proc.returncode == 1
    assert 'preempted by goal' in procs.log_text('cli_a')
    assert probe.spin_until(lambda: accepted(events, b), 30)
    goal_pub.publish(cv.make_joint_state([], 0, position=c))
    assert probe.spin_until(lambda: second.proc.poll() is not None, 60), 'B not preempted'
    assert second.proc.returncode == 1
    assert 'on the goal topic' in procs.log_text('cli_b')
    assert probe.spin_until(lambda: planner[-1]['state'] == 'reached', WALL_S), planner[-1]
    q, _ = joints(probe)
    np.testing.assert_allclose(q, c, atol=0.03)


def test_ctrl_c_cancels_the_goal_and_the_arm_comes_to_rest(stack, procs):
    probe, _, planner, events = stack
    goal = [2.0, -0.3, 0.4]
    c = cli(procs, 'cli', *goal, '--wait', '--timeout', WALL_S)
    assert probe.spin_until(lambda: accepted(events, goal), 90), procs.log_text('cli')
    t_move = sim_time(probe) + 1.5
    assert probe.spin_until(lambda: sim_time(probe) >= t_move, 60)
    _, v = joints(probe)
    assert abs(v[0]) > 0.3                                   # moving
    c.proc.send_signal(signal.SIGINT)
    assert probe.spin_until(lambda: c.proc.poll() is not None, 60), 'CLI did not stop'
    assert c.proc.returncode == 1
    assert 'interrupted: goal cancelled' in procs.log_text('cli')
    assert any(e['event'] == 'cancelled' for e in events)
    t_end = sim_time(probe) + 1.5
    assert probe.spin_until(lambda: sim_time(probe) >= t_end, 60)
    _, v = joints(probe)
    assert np.max(np.abs(v)) < 0.02
    assert planner[-1]['state'] == 'idle'


def test_result_codes_are_the_action_definitions():
    from flexarm_nodes.planning.goal_action import ResultCode

    cls = action('move_to_goal').action_class()
    assert {c.name: c.value for c in ResultCode} == \
        {c.name: getattr(cls.Result, c.name) for c in ResultCode}
