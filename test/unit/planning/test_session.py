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
    return PlannerSession(planner, NAMES, quiet_until_goal=True)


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


# ---------------------------------------------------------------- commanding and restarts
REST = [-1.5708, -0.7854, 1.5708]              # the reported plant's initial_q
SADDLE = [-1.5708, -np.pi / 2, 1.5708]         # q2 = −π/2: f11 = 0, the tie-break's case


def _noisy(rng, q, size):
    return np.asarray(q) + rng.normal(0.0, size, 3)


@pytest.mark.parametrize('q', [REST, SADDLE], ids=['rest', 'q2 saddle'])
def test_before_the_first_goal_nothing_is_commanded(planner, q):
    """Report 1 (timer mode): no velocity_reference at all until a goal, whatever the
    measured state (noise, the saddle, β > 0); the planner's state is left untouched."""
    planner.clear_goal()
    planner.reset()
    s = PlannerSession(planner, NAMES, quiet_until_goal=True)
    assert planner.beta > 0
    rng = np.random.default_rng(1)
    for _ in range(40):
        tick = s.tick(_noisy(rng, q, 1e-3), rng.normal(0.0, 0.02, 3))
        assert not tick.publish and np.all(tick.u0 == 0.0) and tick.state == 'idle'
    assert s.counts['solves'] == 0 and tick.values['solver_status'] == 'no_goal'
    assert s.on_goal((), [], 'c').kind == 'cancelled'       # a cancel commands nothing
    assert not s.tick(q).publish


@pytest.mark.parametrize('q', [REST, SADDLE], ids=['rest', 'q2 saddle'])
def test_lockstep_idle_commands_exact_zero_at_rest_with_noise(planner, q):
    """Report 1 (lockstep answers every tick): an arm at rest with joint_states noise below
    Δt·a_max gets exactly zero, also at the saddle with β > 0 (no solve without a goal)."""
    planner.clear_goal()
    planner.reset()
    s = PlannerSession(planner, NAMES, quiet_until_goal=False)
    rng = np.random.default_rng(2)
    for _ in range(40):
        tick = s.tick(_noisy(rng, q, 1e-3), rng.normal(0.0, 0.01, 3))
        assert tick.publish and np.all(tick.u0 == 0.0)


@pytest.mark.parametrize('q', [REST, SADDLE], ids=['rest', 'q2 saddle'])
def test_goal_at_the_current_position_does_not_move_the_arm(planner, q):
    """A goal where the arm already is, with β > 0 and the cold-start tie-break: the cost
    c_Q(α + βc_C) vanishes there, so the plan stays put."""
    planner.clear_goal()
    planner.reset()
    s = PlannerSession(planner, NAMES)
    s.on_goal((), q, 'here')
    x = np.array(q)
    for _ in range(40):
        tick = s.tick(x, np.zeros(3))
        x = x + 0.05 * tick.u0
    assert np.max(np.abs(x - q)) < 1e-3 and tick.state == 'reached'


def test_first_command_continues_the_measured_motion_within_a_max(planner):
    planner.clear_goal()
    planner.reset()
    s = PlannerSession(planner, NAMES)
    s.on_goal((), [1.5708, -0.7854, 1.5708], 'g')
    v = np.array([0.4, -0.3, 0.0])                 # the arm is moving when the planner joins
    tick = s.tick([0.0, -0.7854, 1.5708], v)
    assert tick.publish and tick.result.ok
    assert np.all(np.abs(tick.u0 - v) <= 0.05 + 1e-12)
    # later ticks plan from the previous command, not from the (noisy) measurement
    again = s.tick([0.02, -0.8, 1.5708], np.array([5.0, 5.0, 5.0]))
    assert np.all(np.abs(again.u0 - tick.u0) <= 0.05 + 1e-12)


@pytest.mark.parametrize('v', [[6.8, -6.8, 0.0], [float('nan'), 0.2, float('inf')]],
                         ids=['beyond u_max', 'non-finite'])
def test_first_command_from_an_unusable_velocity_stays_bounded(planner, v):
    planner.clear_goal()
    planner.reset()
    s = PlannerSession(planner, NAMES)
    s.on_goal((), [1.5708, -0.7854, 1.5708], 'g')
    tick = s.tick([0.0, -0.7854, 1.5708], v)
    u_prev = np.clip(np.nan_to_num(v, nan=0.0, posinf=0.0), -0.5, 0.5)
    assert np.all(np.isfinite(tick.u0)) and np.all(np.abs(tick.u0) <= 0.5)
    assert np.all(np.abs(tick.u0 - u_prev) <= 0.05 + 1e-12)


def test_reached_and_cancelled_goals_decelerate_within_a_max(planner):
    planner.clear_goal()
    planner.reset()
    s = PlannerSession(planner, NAMES)
    s.on_goal((), [0.6, -0.7854, 1.5708], 'g')
    q, us = np.array([0.0, -0.7854, 1.5708]), [np.zeros(3)]
    states = []
    for k in range(120):
        if k == 90:
            s.on_goal((), [-0.5, -0.7854, 1.5708], 'h')   # back: then cancelled mid-move
        if k == 100:
            s.on_goal((), [], 'c')
        tick = s.tick(q, us[-1])
        states.append(tick.state)
        us.append(tick.u0)
        q = q + 0.05 * tick.u0
    assert 'reached' in states[:90] and states[-1] == 'idle'
    du = np.diff(np.array(us), axis=0)
    assert np.all(np.abs(du) <= 0.05 + 1e-9)
    np.testing.assert_allclose(us[-1], 0.0)


def test_stale_joint_states_command_nothing_before_the_first_goal(planner):
    planner.clear_goal()
    planner.reset()
    s = PlannerSession(planner, NAMES, quiet_until_goal=True)
    assert not s.stale(REST).publish
    s.on_goal((), [0.0, -0.7854, 1.5708], 'g')
    s.tick(REST, np.zeros(3))
    tick = s.stale(REST)
    assert tick.publish and tick.result.safe and np.all(np.isfinite(tick.u0))


def test_status_names_the_instance_and_counts_ignored_samples(planner):
    planner.clear_goal()
    s = PlannerSession(planner, NAMES, instance='abc')
    s.ignore_sample()
    values = s.tick(REST).values
    assert values['instance'] == 'abc' and values['ignored_joint_states'] == '1'
    assert PlannerSession(planner, NAMES).instance != PlannerSession(planner, NAMES).instance


def test_progress_resends_after_a_planner_restart():
    p = GoalProgress('me')
    p.on_status({'event': 'accepted', 'goal_id': 'me', 'instance': 'A'})
    p.on_status({'state': 'moving', 'goal_id': 'me', 'instance': 'A'})
    assert p.outcome == 'accepted'
    p.on_status({'state': 'idle', 'goal_id': '', 'instance': 'B'})      # restarted, no goal
    assert p.outcome == 'pending' and p.restarts == 1
    p.on_status({'state': 'idle', 'goal_id': '', 'instance': 'B'})
    assert p.restarts == 1
    p.on_status({'event': 'accepted', 'goal_id': 'me', 'instance': 'B'})
    p.on_status({'state': 'reached', 'goal_id': 'me', 'instance': 'B'})
    assert p.outcome == 'reached'


def test_progress_restarted_planner_with_another_goal_preempts():
    p = GoalProgress('me')
    p.on_status({'event': 'accepted', 'goal_id': 'me', 'instance': 'A'})
    p.on_status({'state': 'moving', 'goal_id': 'other', 'instance': 'B'})
    assert p.outcome == 'preempted' and 'other' in p.reason


def test_a_non_finite_result_is_never_passed_on(planner, monkeypatch):
    """Belt and braces behind the planner's own guards: a non-finite command or plan from
    the planner is replaced (zero command, plan held at x_0) and counted."""
    from flexarm_nodes.planning.mpc import MpcResult

    planner.clear_goal()
    s = PlannerSession(planner, NAMES)
    s.on_goal((), [0.5, -0.7854, 1.5708], 'g')
    K = planner.settings.horizon
    bad = MpcResult('ok', np.array([np.nan, 0.1, 0.0]), np.full((K + 1, 3), np.inf),
                    np.full((K, 3), np.nan))
    monkeypatch.setattr(planner, 'step', lambda *a, **k: bad)
    tick = s.tick(REST)
    assert np.all(np.isfinite(tick.u0)) and tick.u0[1] == 0.1
    assert np.all(np.isfinite(tick.result.x)) and np.all(tick.result.u == 0.0)
    assert s.counts['nonfinite_commands'] == 2


@pytest.mark.parametrize('q', [[np.nan, 0.0, 0.0], [0.0, np.inf, 0.0], [0.0, 0.0]])
def test_a_bad_measured_q_is_refused_before_the_solver(planner, q):
    from flexarm_nodes.planning.errors import GoalRejected

    planner.clear_goal()
    planner.reset()
    planner.set_goal([0.5, -0.7854, 1.5708])
    with pytest.raises(GoalRejected, match='measured q'):
        planner.step(q)


def test_an_action_goal_accepted_by_a_planner_that_died_before_its_status_named_it():
    """`flexarm goal` (the action client) knows its goal was accepted from the response, but
    no status named the accepting instance yet: a status from an instance seen before the
    response is that planner (an idle one published before it accepted); one from an unseen
    instance without a goal is a restarted planner (resend)."""
    from flexarm_nodes.planning.progress import GoalProgress

    p = GoalProgress('abc')
    p.server_accepted(frozenset({'first'}))
    assert p.outcome == 'accepted' and p.instance == ''
    p.on_status({'goal_id': '', 'instance': 'first', 'state': 'idle'})   # stale, same planner
    assert p.outcome == 'accepted' and p.instance == 'first'
    p.on_status({'goal_id': '', 'instance': 'second', 'state': 'idle'})
    assert p.outcome == 'pending' and p.restarts == 1
    q = GoalProgress('abc')
    q.server_accepted(frozenset({'first'}))
    q.on_status({'goal_id': '', 'instance': 'second', 'state': 'idle'})  # first died unheard
    assert q.outcome == 'pending' and q.restarts == 1
    r = GoalProgress('abc')
    r.server_accepted()                       # nothing seen before: the first to speak
    r.on_status({'goal_id': '', 'instance': 'x', 'state': 'idle'})
    assert r.outcome == 'accepted' and r.instance == 'x'
