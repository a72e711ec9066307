"""[EAMPC] MPC: formulation, terminal treatment, closed-loop results of Table 2."""
import numpy as np
import pytest

from flexarm_nodes.planning import closed_loop
from flexarm_nodes.planning.errors import GoalRejected, PlannerNotReady, PlanningConfigError
from flexarm_nodes.planning.mpc import MpcPlanner
from flexarm_nodes.planning.reference import experiment, planner_chain
from flexarm_nodes.planning.settings import MpcSettings

CHAIN = planner_chain('tudora3')   # the tudora3 plant's chain


def planner(**kw) -> MpcPlanner:
    return MpcPlanner(MpcSettings(**kw), CHAIN).setup()


@pytest.fixture(scope='module')
def runs():
    """Closed-loop runs (ideal inner loop) of experiments 1, 3, 4, conventional and aware."""
    out = {}
    for ex, duration in ((1, 3.0), (3, 9.0), (4, 7.0)):
        q0, goal = experiment(ex)
        for beta in (0.0, 1.5):
            out[ex, beta] = closed_loop.run(planner(beta=beta), q0, goal, duration)
    return out


def test_experiment1_aware_equals_conventional(runs):
    np.testing.assert_allclose(runs[1, 1.5].q, runs[1, 0.0].q, atol=1e-3)


def test_experiment3_q2_leaves_and_returns_with_high_controllability(runs):
    aware, conv = runs[3, 1.5], runs[3, 0.0]
    q2 = aware.q[:, 1]
    assert np.max(np.abs(q2 + np.pi / 2)) > 0.5          # leaves −π/2 …
    assert abs(q2[-1] + np.pi / 2) < 0.05                 # … and returns
    assert aware.f[:, 0, 0].max() >= 0.8
    assert conv.f[:, 0, 0].max() < 0.05                   # conventional stays at f11 ≈ 0


def test_experiment4_second_joint_is_delayed(runs):
    def half_way(run):
        return run.t[np.argmax(run.q[:, 1] < -np.pi / 4)]

    assert half_way(runs[4, 1.5]) - half_way(runs[4, 0.0]) >= 1.0


def test_constraints_never_violated(runs):
    s = MpcSettings()
    for run in runs.values():
        assert np.all(np.abs(run.u) <= np.asarray(s.u_max) + 1e-9)
        du = np.diff(np.vstack([np.zeros((1, 3)), run.u]), axis=0) / s.dt
        assert np.all(np.abs(du) <= np.asarray(s.a_max) + 1e-6)
        assert np.all(run.q >= np.asarray(s.x_min) - 1e-9)
        assert np.all(run.q <= np.asarray(s.x_max) + 1e-9)
        assert all(st in ('ok', 'max_iter') for st in run.statuses)


def test_plan_satisfies_euler_dynamics_and_starts_at_q():
    p = planner()
    q0, goal = experiment(2)
    p.set_goal(goal)
    res = p.step(q0)
    np.testing.assert_allclose(res.x[0], q0, atol=1e-9)
    np.testing.assert_allclose(res.x[1:] - res.x[:-1], 0.05 * res.u, atol=1e-6)


@pytest.mark.parametrize('solver', ['fatrop', 'ipopt'])
def test_l1_terminal_equals_hard_constraint_when_feasible(solver):
    """Exact penalty: same optimum (so the same first control) as x_K = x_f (eq. 18)."""
    tight = dict(tol=1e-8, max_iter=300, solver=solver)
    q0 = np.array([1.0, -0.8, 1.2])
    goal = np.array([1.3, -1.0, 1.4])
    u_prev = np.array([0.2, 0.0, -0.1])
    plans = {}
    for terminal in ('hard', 'l1'):
        p = planner(terminal=terminal, **tight)
        p.reset(u_prev)
        p.set_goal(goal)
        res = p.step(q0)
        assert res.ok, res.message
        plans[terminal] = res
    np.testing.assert_allclose(plans['l1'].u, plans['hard'].u, atol=1e-4)
    np.testing.assert_allclose(plans['l1'].u0, plans['hard'].u0, atol=1e-6)
    assert plans['l1'].terminal_gap < 1e-6


def test_l1_terminal_stays_feasible_beyond_the_horizon():
    q0, goal = experiment(1)          # π rad at ≤ 0.5 rad/s: x_K = x_f infeasible in 4 s
    hard, l1 = planner(terminal='hard'), planner(terminal='l1')
    for p in (hard, l1):
        p.set_goal(goal)
    assert hard.step(q0).safe         # infeasible: safe fallback, no exception
    res = l1.step(q0)
    assert res.ok and res.terminal_gap > 0.5
    np.testing.assert_allclose(res.u0, [0.05, 0.0, 0.0], atol=1e-4)   # full acceleration


def test_idle_planner_decelerates_to_rest():
    p = planner()
    p.reset(u_prev=[0.5, -0.2, 0.0])
    us = [p.step([0.0, 0.0, 0.0]).u0 for _ in range(12)]
    assert all(np.all(np.abs(u) <= 0.5) for u in us)
    np.testing.assert_allclose(us[0], [0.45, -0.15, 0.0])
    np.testing.assert_allclose(us[-1], 0.0)


def test_fallback_uses_shifted_plan_then_decelerates():
    p = planner()
    q0, goal = experiment(1)
    p.set_goal(goal)
    first = p.step(q0)
    safe = p.fallback(q0 + 0.05 * first.u0)
    assert safe.safe and safe.status == 'failed'
    np.testing.assert_allclose(safe.u0, first.u[1], atol=1e-9)


def test_goal_outside_limits_rejected():
    p = planner()
    with pytest.raises(GoalRejected, match=r'joint 2 = 1\.2 rad outside its limits \[-4, 0\.8\]'):
        p.set_goal([0.0, 1.2, 0.0])
    with pytest.raises(GoalRejected, match='expected 3 joint positions'):
        p.set_goal([0.0, 0.0])
    with pytest.raises(GoalRejected, match='finite'):
        p.set_goal([0.0, float('nan'), 0.0])


def test_step_before_setup_raises():
    with pytest.raises(PlannerNotReady):
        MpcPlanner(MpcSettings(), CHAIN).step([0, 0, 0])


def test_settings_validate_one_line():
    with pytest.raises(PlanningConfigError, match='u_max: expected 3 values'):
        MpcSettings(u_max=(0.5, 0.4))
    with pytest.raises(PlanningConfigError, match='solver'):
        MpcSettings(solver='snopt')


def test_clearance_keeps_tip_outside_sphere():
    # a sphere around the straight arm's tip path at q2 = 0 during a joint-1 move
    sphere = (0.0, 1.0, 0.25, 0.3)
    p = planner(clearance=(sphere,), beta=0.0)
    run = closed_loop.run(p, [-0.5, 0.0, 0.0], [1.5, 0.0, 0.0], 2.0)
    from flexarm_nodes.planning.controllability import tip_function

    tip = tip_function(CHAIN)
    for res_x in [run.q[-1]] + list(run.q):
        d = np.linalg.norm(np.array(tip(res_x)).ravel() - np.array(sphere[:3]))
        assert d >= sphere[3] - 1e-3
