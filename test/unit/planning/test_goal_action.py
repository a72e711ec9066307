"""MoveToGoal action goals over a planner session (ROS-free): invalid → INVALID_GOAL and
nothing moves, reached → SUCCESS with feedback, preemption by an action or a topic goal,
cancel → CANCELED once the command is at rest."""
import numpy as np
import pytest

from flexarm_nodes.planning.goal_action import ActionGoals, ResultCode
from flexarm_nodes.planning.mpc import MpcPlanner
from flexarm_nodes.planning.reference import tudora3_reference_chain
from flexarm_nodes.planning.session import PlannerSession
from flexarm_nodes.planning.settings import MpcSettings

NAMES = ('joint1', 'joint2', 'joint3')
DT = 0.05


@pytest.fixture(scope='module')
def planner():
    return MpcPlanner(MpcSettings(), tudora3_reference_chain()).setup()


@pytest.fixture
def goals(planner):
    planner.clear_goal()
    planner.reset()
    return ActionGoals(PlannerSession(planner, NAMES, quiet_until_goal=True))


def run(goals, q, steps):
    """Ideal velocity tracking q ← q + Δt u_0; the outcomes and feedback of every tick."""
    outcomes, feedback = [], []
    for _ in range(steps):
        tick = goals.session.tick(q)
        out, fb = goals.after_tick(tick)
        outcomes += out
        feedback += [fb] if fb is not None else []
        q = q + DT * tick.u0
        if out:
            break
    return q, outcomes, feedback


@pytest.mark.parametrize('names, positions, reason', [
    ((), [0.0, 0.0], 'expected 3 joint positions, got 2'),
    ((), [0.0, float('nan'), 0.0], 'must be a finite angle'),
    ((), [0.0, 2.0, 0.0], 'joint2 = 2 rad outside its limits'),
    (('joint1', 'joint2', 'elbow'), [0.0, 0.0, 0.0], "unknown joint 'elbow'"),
    ((), [], 'no joint positions'),
])
def test_invalid_goal_ends_invalid_goal_with_its_reason_and_nothing_moves(goals, names,
                                                                          positions, reason):
    [out] = goals.start('g', names, positions)
    assert out.goal_id == 'g' and out.status == 'aborted'
    assert out.code == ResultCode.INVALID_GOAL and reason in out.message
    assert goals.active == '' and goals.last_event.kind == 'rejected'
    tick = goals.session.tick([0.0, -0.5, 0.5])
    assert np.all(tick.u0 == 0.0)


def test_invalid_goal_keeps_the_active_goal(goals):
    assert goals.start('a', (), [0.3, -0.5, 0.6]) == []
    [out] = goals.start('b', (), [0.3, 9.0, 0.6])
    assert out.goal_id == 'b' and out.code == ResultCode.INVALID_GOAL
    assert goals.active == 'a' and goals.session.goal_id == 'a'


def test_goal_is_reached_with_feedback(goals):
    goal = np.array([0.3, -0.5, 0.6])
    assert goals.start('a', (), goal) == []
    q, outcomes, feedback = run(goals, np.array([0.0, -0.3, 0.4]), 400)
    [out] = outcomes
    assert out.goal_id == 'a' and out.status == 'succeeded' and out.reached
    assert np.max(np.abs(q - goal)) <= 0.011
    d = [fb.distance for fb in feedback]
    assert d[0] == pytest.approx(np.linalg.norm(goal - [0.0, -0.3, 0.4]))
    assert d[-1] < d[0]
    assert all(len(fb.controllability) == 2 and all(0.0 <= c <= 1.0 for c in
                                                    fb.controllability) for fb in feedback)
    assert all(fb.solve_time > 0.0 for fb in feedback)
    assert goals.active == '' and run(goals, q, 3)[2] == []     # no feedback after the end


def test_a_newer_action_goal_preempts(goals):
    goals.start('a', (), [1.0, -0.3, 0.4])
    [out] = goals.start('b', (), [-1.0, -0.3, 0.4])
    assert out.goal_id == 'a' and out.status == 'aborted' and out.code == ResultCode.STOPPED
    assert 'preempted by goal b' in out.message and goals.active == 'b'


@pytest.mark.parametrize('positions, text', [
    ([0.5, -0.3, 0.4], 'preempted by goal t on the goal topic'),
    ([], 'cancelled on the goal topic'),
])
def test_a_topic_goal_or_cancel_ends_the_action_goal(goals, positions, text):
    goals.start('a', (), [1.0, -0.3, 0.4])
    goals.session.on_goal((), positions, 't')           # what the goal topic does
    [out] = goals.check()
    assert out.goal_id == 'a' and out.code == ResultCode.STOPPED and out.message == text
    assert goals.active == ''


def test_cancel_decelerates_and_ends_canceled_at_rest(goals):
    goals.start('a', (), [2.0, -0.3, 0.4])
    q, outcomes, _ = run(goals, np.array([0.0, -0.3, 0.4]), 30)        # moving
    assert outcomes == []
    goals.cancel('a')
    assert goals.last_event.kind == 'cancelled'
    speeds = []
    outcomes = []
    for _ in range(200):
        tick = goals.session.tick(q)
        speeds.append(float(np.max(np.abs(tick.u0))))
        outcomes, _ = goals.after_tick(tick)
        q = q + DT * tick.u0
        if outcomes:
            break
    [out] = outcomes
    assert out.status == 'canceled' and out.code == ResultCode.CANCELED
    assert speeds[0] > 0.1 and speeds[-1] == 0.0             # decelerated, not stopped dead
    assert np.all(np.diff(speeds) <= 1e-9)


def test_shutdown_ends_the_active_goal_planner_failed(goals):
    goals.start('a', (), [1.0, -0.3, 0.4])
    [out] = goals.shutdown()
    assert out.code == ResultCode.PLANNER_FAILED and goals.shutdown() == []


def test_an_action_goal_replaces_a_topic_goal(goals):
    goals.session.on_goal((), [1.0, -0.3, 0.4], 't')
    assert goals.start('a', (), [0.5, -0.3, 0.4]) == []
    assert goals.session.goal_id == 'a' and goals.check() == []
    np.testing.assert_allclose(goals.session.planner.goal, [0.5, -0.3, 0.4])
