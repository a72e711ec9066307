"""The outer + inner cascade over real DDS in lockstep (tudora3): plant_sim,
velocity_controller and mpc_planner in separate processes; the test only sends goals and
watches joint_states and the planner's status."""
from __future__ import annotations

import numpy as np
import pytest

from flexarm_msgs_py import convert as cv
from test.integration.planning.conftest import NAMES, joints, sim_time

pytestmark = pytest.mark.ros


def send(goal_pub, positions, names=()):
    goal_pub.publish(cv.make_joint_state(list(names), 0, position=list(positions)))


def test_goal_is_reached(stack):
    probe, goal_pub, planner, events = stack
    goal = [0.3, -0.5, 0.6]
    send(goal_pub, goal)
    assert probe.spin_until(lambda: planner[-1]['state'] == 'reached', 120), planner[-1]
    q, _ = joints(probe)
    np.testing.assert_allclose(q, goal, atol=0.03)


def test_every_rejected_goal_leaves_the_arm_at_rest(stack):
    probe, goal_pub, planner, events = stack
    q_start, _ = joints(probe)
    for positions, names in (([0.0, 0.0], ()), ([0.0, float('nan'), 0.0], ()),
                             ([0.0, 1.5, 0.0], ()), ([0.1, 0.1, 0.1], ('a', 'b', 'c'))):
        send(goal_pub, positions, names)
    assert probe.spin_until(lambda: len(events) >= 4, 30)
    assert [e['event'] for e in events] == ['rejected'] * 4
    t_end = sim_time(probe) + 1.0
    assert probe.spin_until(lambda: sim_time(probe) >= t_end, 60)
    q, v = joints(probe)
    assert np.max(np.abs(q - q_start)) < 5e-3 and np.max(np.abs(v)) < 5e-3
    assert all(float(x) == 0.0 for x in planner[-1]['command'].split())


def test_cancel_brings_the_arm_to_rest(stack):
    probe, goal_pub, planner, events = stack
    send(goal_pub, [2.0, -0.3, 0.4])
    t_move = sim_time(probe) + 1.5
    assert probe.spin_until(lambda: sim_time(probe) >= t_move, 60)
    _, v = joints(probe)
    assert abs(v[0]) > 0.3
    send(goal_pub, [])
    assert probe.spin_until(lambda: any(e['event'] == 'cancelled' for e in events), 30)
    t_end = sim_time(probe) + 1.5
    assert probe.spin_until(lambda: sim_time(probe) >= t_end, 60)
    _, v = joints(probe)
    assert np.max(np.abs(v)) < 0.02
    assert planner[-1]['state'] == 'idle'


#: joint speed allowed above the planner's u_max = 0.5 rad/s (10 %): the velocity loop's
#: tracking error and the links' vibration in the measured joint velocity (≈ 0.005 seen)
SPEED_MARGIN = 0.05


def test_goal_survives_a_killed_planner(stack, procs):
    """SIGKILL of mpc_planner 1.5 s into a move, a new one started: the lockstep cascade
    waits for it, `flexarm goal --wait` resends its goal, the new planner continues from
    the measured motion and reaches the goal; joint speeds stay near u_max throughout."""
    import sys

    probe, goal_pub, planner, events = stack
    goal = [1.2, -0.3, 0.4]
    cli = procs.start('cli', [sys.executable, '-m', 'flexarm_nodes.cli.main', 'goal',
                              *map(str, goal), '--wait', '--timeout', '300'])
    assert probe.spin_until(lambda: any(e['event'] == 'accepted' for e in events), 90), \
        'no goal from the CLI'
    t_kill = sim_time(probe) + 1.5
    assert probe.spin_until(lambda: sim_time(probe) >= t_kill, 120)
    first = next(c for c in procs.children if c.name == 'mpc')
    first.proc.kill()
    first.proc.wait(timeout=30)
    _, v_kill = joints(probe)
    assert abs(v_kill[0]) > 0.3                      # killed mid-move
    procs.start_node('mpc_2', 'mpc_planner', params={'lockstep': True})
    assert probe.spin_until(lambda: cli.proc.poll() is not None, 300), 'goal not reached'
    assert cli.proc.returncode == 0, procs.log_text('cli')
    assert 'resending' in procs.log_text('cli')
    q, _ = joints(probe)
    np.testing.assert_allclose(q, goal, atol=0.03)
    speeds = np.array([np.abs(cv.read_joint_field(m, 'velocity', NAMES))
                       for m in probe.msgs['joint_states']])
    assert speeds.max() <= 0.5 + SPEED_MARGIN, speeds.max()
