"""FollowJointTrajectory over DDS as MoveIt uses it: plant_sim (tudora3, realtime) and
velocity_controller as processes, the action client in a third process
(test/support/fjt_client.py, JSON lines), the test process observing joint_states.

A valid goal runs with feedback and SUCCEEDS at its target; a goal that violates the
velocity limit ends INVALID_GOAL with an error string and nothing moves; an invalid second
goal leaves the running one alone; a valid second goal preempts the first (ABORTED,
INVALID_GOAL, as joint_trajectory_controller on Jazzy) and SUCCEEDS; a canceled goal ends
CANCELED and the arm comes to rest short of its target; a path tolerance violated ends
PATH_TOLERANCE_VIOLATED (the arm stops short), a goal tolerance not reached in
goal_time_tolerance GOAL_TOLERANCE_VIOLATED."""
from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest

from test.integration.safety.conftest import Q0, WALL_CAP_S, Arm, node_params

pytestmark = pytest.mark.ros

CLIENT = Path(__file__).resolve().parents[2] / 'support' / 'fjt_client.py'
NAMES = ['joint1', 'joint2', 'joint3']


@pytest.fixture
def arm(procs, ros_context):
    a = Arm(procs, ros_context, node_params())
    try:
        a.start('plant_sim', 'velocity_controller')
        a.wait_samples(200)
        # the controller steps (its motor_effort answers joint_states): it knows q
        assert a.wait(lambda: len(a.effort_stamps) > 100, WALL_CAP_S), 'no motor_effort'
        yield a
    finally:
        procs.stop()
        a.close()


def run_client(arm: Arm, plan: dict) -> list[dict]:
    """Run the client process to its end (the observer spinning meanwhile); its events."""
    tag = f'fjt_client-{sum(1 for c in arm.procs.children if c.name.startswith("fjt"))}'
    child = arm.procs.start(tag, [sys.executable, str(CLIENT), '--namespace', '/flexarm',
                                  json.dumps({'timeout': WALL_CAP_S - 20, **plan})])
    assert arm.wait(lambda: child.proc.poll() is not None, WALL_CAP_S), 'client still running'
    lines = arm.procs.log_text(tag).splitlines()
    events = [json.loads(x) for x in lines if x.startswith('{')]
    assert child.proc.returncode == 0, '\n'.join(lines[-20:])
    return events


def results(events) -> dict[int, dict]:
    return {e['goal']: e for e in events if e['event'] == 'result'}


def feedback(events, goal: int = 0) -> list[dict]:
    return [e for e in events if e['event'] == 'feedback' and e['goal'] == goal]


def move(delta, seconds: float, order=(2, 0, 1), **extra) -> dict:
    """A goal from Q0 by `delta` (rad per joint) in `seconds`, joints named in `order`, one
    point (the controller starts it from the present state, at rest at the end)."""
    target = np.asarray(Q0) + np.asarray(delta)
    return {'joint_names': [NAMES[j] for j in order],
            'points': [{'t': seconds, 'positions': [float(target[j]) for j in order],
                        'velocities': [0.0, 0.0, 0.0]}], **extra}


def test_a_goal_succeeds_with_feedback_and_an_invalid_goal_moves_nothing(arm):
    before = arm.mark()
    events = run_client(arm, {'goals': [move([2.0, 0.0, 0.0], 0.5)]})   # ≈ 6 rad/s > 2
    r = results(events)[0]
    assert (r['status'], r['error_code']) == ('ABORTED', -1)
    assert 'joint1 velocity' in r['error_string'] and 'exceeds the limit 2' in \
        r['error_string']
    assert not feedback(events)
    still = arm.window(before)
    assert still.displacement < 2e-3, f'moved {still.displacement:.4f} rad on a rejected goal'

    target = np.asarray(Q0) + [0.3, 0.0, -0.3]
    events = run_client(arm, {'goals': [move([0.3, 0.0, -0.3], 2.0)]})
    r = results(events)[0]
    assert (r['status'], r['error_code'], r['error_string']) == ('SUCCEEDED', 0, '')
    fb = feedback(events)
    assert len(fb) >= 5, f'{len(fb)} feedback messages'
    assert fb[0]['names'] == NAMES
    mid = fb[len(fb) // 2]
    err = np.asarray(mid['desired']) - np.asarray(mid['actual'])
    assert np.asarray(mid['error']) == pytest.approx(err, abs=1e-9)
    assert np.max(np.abs(err)) < 0.05
    assert float(np.max(np.abs(arm.q() - target))) <= 0.02      # the goal tolerance


def test_a_new_goal_preempts_the_running_one_and_cancel_stops_the_arm(arm):
    # an invalid new goal leaves the running one alone
    running = move([0.3, 0.0, 0.0], 3.0)
    invalid = move([3.0, 0.0, 0.0], 0.5, send_after_feedback=10)
    r = results(run_client(arm, {'goals': [running, invalid]}))
    assert (r[1]['status'], r[1]['error_code']) == ('ABORTED', -1)
    assert (r[0]['status'], r[0]['error_code']) == ('SUCCEEDED', 0)

    first = move([0.8, 0.0, 0.0], 6.0)
    second = move([-0.3, 0.0, 0.0], 3.0, send_after_feedback=10)
    events = run_client(arm, {'goals': [first, second]})
    r = results(events)
    assert (r[0]['status'], r[0]['error_code']) == ('ABORTED', -1)
    assert 'preempted' in r[0]['error_string']
    assert (r[1]['status'], r[1]['error_code']) == ('SUCCEEDED', 0)
    assert float(np.max(np.abs(arm.q() - (np.asarray(Q0) + [-0.3, 0.0, 0.0])))) <= 0.02

    start = arm.q().copy()
    events = run_client(arm, {'goals': [move([0.5, 0.0, 0.0], 5.0)],
                              'cancel_after_feedback': 10})
    assert any(e['event'] == 'cancel' for e in events)
    r = results(events)[0]
    assert r['status'] == 'CANCELED'
    assert arm.wait_rest(), 'the arm did not come to rest after the cancel'
    moved = float(arm.q()[0] - start[0])
    assert 0.0 < moved < 0.5 - 0.1, f'joint1 moved {moved:.3f} rad of the 0.5 rad goal'


def test_tolerance_violations_abort_with_their_codes_and_the_arm_stops(arm):
    tight_path = move([0.4, 0.0, 0.0], 3.0,
                      path_tolerance=[{'name': 'joint1', 'position': 1e-5}])
    r = results(run_client(arm, {'goals': [tight_path]}))[0]
    assert (r['status'], r['error_code']) == ('ABORTED', -4)
    assert 'joint joint1 position error' in r['error_string']
    assert arm.wait_rest(), 'the arm did not come to rest after the path violation'
    assert float(arm.q()[0] - Q0[0]) < 0.4 - 0.1                 # stopped short

    target = arm.q() + [0.1, 0.0, 0.0]       # a move: the links ring at its end
    unreachable = {'joint_names': NAMES,
                   'points': [{'t': 0.5, 'positions': target.tolist(),
                               'velocities': [0.0, 0.0, 0.0]}],
                   'goal_tolerance': [{'name': n, 'position': 1e-9} for n in NAMES],
                   'goal_time_tolerance': 0.2}
    r = results(run_client(arm, {'goals': [unreachable]}))[0]
    assert (r['status'], r['error_code']) == ('ABORTED', -5)
    assert 'goal_time_tolerance 0.2 s' in r['error_string']
