"""Goal session (ROS-free): accept / reject / cancel / preempt / overrun, and CLI progress."""
import numpy as np
import pytest

from flexarm_nodes.planning.mpc import MpcPlanner
from flexarm_nodes.planning.progress import GoalProgress, ResidualStrain
from flexarm_nodes.planning.reference import tudora3_reference_chain
from flexarm_nodes.planning.session import PlannerSession
from flexarm_nodes.planning.settings import MpcSettings

NAMES = ('joint1', 'joint2', 'joint3')


@pytest.fixture(scope='module')
def planner():
    return MpcPlanner(MpcSettings(), tudora3_reference_chain()).setup()


@pytest.fixture
def session(planner):
    planner.clear_goal()
    planner.reset()
    return PlannerSession(planner, NAMES)


@pytest.mark.parametrize('names, positions, reason', [
    ((), [0.0, 0.0], 'expected 3 joint positions, got 2'),
    ((), [0.0, float('nan'), 0.0], 'must be a finite angle'),
    ((), [0.0, 2.0, 0.0], 'joint2 = 2 rad outside its limits'),
    (('joint1', 'joint2', 'elbow'), [0.0, 0.0, 0.0], "unknown joint 'elbow'"),
    (('joint1', 'joint2'), [0.0, 0.0, 0.0], '2 names but 3 positions'),
])
def test_invalid_goal_rejected_with_reason_and_nothing_moves(session, names, positions,
                                                             reason):
    event = session.on_goal(names, positions, 'g')
    assert event.kind == 'rejected' and reason in event.reason
    tick = session.tick([0.0, -0.5, 0.5])
    assert tick.state == 'rejected' and np.all(tick.u0 == 0.0)


def test_named_goal_in_any_order_and_preemption(session):
    ev = session.on_goal(('joint3', 'joint1', 'joint2'), [0.3, 0.1, -0.2], 'a')
    assert ev.kind == 'accepted' and ev.goal == (0.1, -0.2, 0.3)
    assert session.tick([0.0, 0.0, 0.0]).state == 'moving'
    assert session.on_goal((), [0.5, 0.0, 0.0], 'b').kind == 'accepted'
    np.testing.assert_allclose(session.planner.goal, [0.5, 0.0, 0.0])
    assert session.goal_id == 'b'


def test_rejected_goal_keeps_the_active_one(session):
    session.on_goal((), [0.5, 0.0, 0.0], 'a')
    assert session.on_goal((), [0.5, 9.0, 0.0], 'b').kind == 'rejected'
    assert session.goal_id == 'a' and session.tick([0.0, 0.0, 0.0]).state == 'moving'


def test_empty_goal_cancels_and_decelerates(session):
    session.on_goal((), [2.0, 0.0, 0.0], 'a')
    q = np.zeros(3)
    for _ in range(20):
        q = q + 0.05 * session.tick(q).u0
    assert session.on_goal((), [], 'c').kind == 'cancelled'
    us = [session.tick(q).u0 for _ in range(12)]
    assert session.state == 'idle'
    np.testing.assert_allclose(us[-1], 0.0)


def test_overrun_gives_safe_command_and_is_counted(session):
    session.deadline = 1e-9
    session.on_goal((), [1.0, 0.0, 0.0], 'a')
    tick = session.tick([0.0, 0.0, 0.0])
    assert tick.result.safe and session.counts['overruns'] == 1 and 'overran' in tick.warn
    assert np.all(np.abs(tick.u0) <= 0.05 + 1e-12)


def test_a_resent_goal_is_acknowledged_without_restarting(session):
    """A sender resends its goal until it hears the acceptance (flexarm goal does, since
    a first DDS sample can be lost while matching): the repeat changes nothing."""
    assert session.on_goal((), [0.0, 0.0, 0.005], 'a').kind == 'accepted'
    assert session.tick([0.0, 0.0, 0.0]).state == 'reached'
    again = session.on_goal((), [0.0, 0.0, 0.005], 'a')
    assert again.kind == 'accepted' and 'repeat' in again.reason
    assert session.state == 'reached' and session.counts['accepted'] == 1
    other = session.on_goal((), [0.0, 0.0, 0.005], 'b')     # same target, new id: a new goal
    assert other.kind == 'accepted' and other.reason == '' and session.counts['accepted'] == 2
    moved = session.on_goal((), [0.1, 0.0, 0.005], 'b')     # same id, new target: new goal
    assert moved.reason == '' and session.state == 'moving'
    np.testing.assert_allclose(session.planner.goal, [0.1, 0.0, 0.005])


def test_reached_state(session):
    session.on_goal((), [0.0, 0.0, 0.005], 'a')
    assert session.tick([0.0, 0.0, 0.0]).state == 'reached'
    assert session.tick([0.0, 0.0, 0.0]).values['goal_id'] == 'a'


def test_progress_follows_one_goal():
    p = GoalProgress('me')
    p.on_status({'event': 'accepted', 'goal_id': 'me'})
    assert p.outcome == 'accepted'
    p.on_status({'state': 'moving', 'goal_id': 'me', 'distance': '0.3'})
    assert not p.done
    p.on_status({'state': 'reached', 'goal_id': 'me'})
    assert p.outcome == 'reached'
    q = GoalProgress('me')
    q.on_status({'event': 'rejected', 'goal_id': 'me', 'reason': 'goal: bad'})
    assert q.outcome == 'rejected' and q.reason == 'goal: bad'
    r = GoalProgress('me')
    r.on_status({'event': 'accepted', 'goal_id': 'me'})
    r.on_status({'event': 'accepted', 'goal_id': 'other'})
    assert r.outcome == 'preempted'
    c = GoalProgress('me', cancel=True)
    c.on_status({'event': 'cancelled', 'goal_id': 'me'})
    c.on_status({'state': 'idle', 'goal_id': 'me', 'command': '0.1 0 0'})
    assert not c.done
    c.on_status({'state': 'idle', 'goal_id': 'me', 'command': '0 0 0'})
    assert c.outcome == 'stopped'


def test_residual_strain_removes_the_static_offset():
    r = ResidualStrain(tau=1.0)
    values = [r.update(k * 0.002, [100.0 + 5.0 * np.sin(2 * np.pi * 3 * k * 0.002), 40.0])
              for k in range(3000)]
    assert 4.0 < max(values[-500:]) < 6.0


def test_single_joint_robot_needs_its_own_box_and_then_plans():
    from flexarm_nodes.planning.errors import PlanningConfigError
    from flexarm_nodes.planning.factory import build_session

    with pytest.raises(PlanningConfigError, match='has 1 joints but x_min/x_max give 3'):
        build_session('piezo_link', {}, 0.01, 0.0)
    s = build_session('piezo_link', dict(x_min=(-3.0,), x_max=(3.0,), u_max=1.0, a_max=5.0),
                      0.01, 0.0)
    assert s.on_goal((), [1.0], 'a').kind == 'accepted'
    assert 0.0 < s.tick([0.0]).u0[0] <= 0.25 + 1e-9
