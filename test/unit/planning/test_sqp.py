"""Real-time SQP (solver='sqp'): same optimum as the NLP solvers, constraints hold."""
import numpy as np
import pytest

from flexarm_nodes.planning import closed_loop
from flexarm_nodes.planning.mpc import MpcPlanner
from flexarm_nodes.planning.reference import experiment, planner_chain
from flexarm_nodes.planning.settings import MpcSettings

CHAIN = planner_chain('tudora3')


def planner(**kw) -> MpcPlanner:
    return MpcPlanner(MpcSettings(**kw), CHAIN).setup()


@pytest.fixture(scope='module')
def solvers():
    return {'sqp': planner(solver='sqp'),
            'fatrop': planner(solver='fatrop', tol=1e-8, max_iter=300),
            'ipopt': planner(solver='ipopt', tol=1e-8, max_iter=300)}


@pytest.mark.parametrize('number', [1, 2, 3, 4])
def test_first_solve_matches_nlp_solvers(solvers, number):
    q0, goal = experiment(number)
    results = {}
    for name, p in solvers.items():
        p.reset()
        p.set_goal(goal)
        results[name] = p.step(q0)
    sqp = results['sqp']
    assert sqp.ok and sqp.status == 'ok'
    assert solvers['sqp'].solver_used == 'sqp'
    np.testing.assert_allclose(sqp.u0, results['fatrop'].u0, atol=1e-4)
    if number != 3:   # experiment 3 starts on the saddle; IPOPT may leave it either way
        np.testing.assert_allclose(sqp.u0, results['ipopt'].u0, atol=1e-4)
    np.testing.assert_allclose(sqp.cost, results['fatrop'].cost, rtol=1e-5)
    np.testing.assert_allclose(sqp.x, results['fatrop'].x, atol=1e-3)


def _check_constraints(res, u_prev, s: MpcSettings):
    np.testing.assert_allclose(res.x[1:] - res.x[:-1], s.dt * res.u, atol=1e-12)
    assert np.all(res.x >= np.asarray(s.x_min) - 1e-7)
    assert np.all(res.x <= np.asarray(s.x_max) + 1e-7)
    assert np.all(np.abs(res.u) <= np.asarray(s.u_max) + 1e-7)
    du = np.diff(np.vstack([u_prev[None, :], res.u]), axis=0) / s.dt
    assert np.all(np.abs(du) <= np.asarray(s.a_max) + 1e-6)


def test_plans_satisfy_constraints_in_closed_loop():
    p = planner()
    s = p.settings
    q0, goal = experiment(4)
    p.set_goal(goal)
    q = q0.copy()
    iterations = []
    for _ in range(40):
        u_prev = p.u_prev.copy()
        res = p.step(q)
        assert res.status == 'ok'
        np.testing.assert_allclose(res.x[0], q, atol=1e-12)
        _check_constraints(res, u_prev, s)
        iterations.append(res.iterations)
        q = q + s.dt * res.u0
    assert np.median(iterations[1:]) < np.median(iterations[:1])   # warm samples are cheaper


def test_closed_loop_cost_equals_fatrop():
    q0, goal = experiment(2)
    runs = {name: closed_loop.run(planner(solver=name), q0, goal, 3.0)
            for name in ('sqp', 'fatrop')}
    np.testing.assert_allclose(runs['sqp'].cost, runs['fatrop'].cost, rtol=1e-4)
    np.testing.assert_allclose(runs['sqp'].q, runs['fatrop'].q, atol=1e-3)


def test_unsupported_settings_fall_back_to_fatrop():
    assert planner(terminal='hard').solver_used == 'fatrop'
    assert planner(clearance=((0.3, 0.0, 0.5, 0.1),)).solver_used == 'fatrop'
    assert planner(terminal='none').solver_used == 'sqp'


def test_terminal_none_and_beta_zero_match_fatrop():
    q0, goal = experiment(4)
    for kw in ({'terminal': 'none'}, {'beta': 0.0}):
        u0 = {}
        for name in ('sqp', 'fatrop'):
            p = planner(solver=name, tol=1e-8, max_iter=300, **kw)
            p.set_goal(goal)
            u0[name] = p.step(q0).u0
        np.testing.assert_allclose(u0['sqp'], u0['fatrop'], atol=1e-4)


def test_start_outside_the_box_is_feasible():
    """q2 above x_max: the box relaxed along the fastest stop keeps the QP feasible (the
    plain box made every such sample fail); see test_recovery.py."""
    p = planner()
    p.set_goal([0.5, 0.0, 0.5])
    res = p.step(np.array([0.0, 0.9, 0.0]))
    assert res.status == 'ok' and not res.safe and res.u0[1] < 0.0


def test_failed_qp_gives_safe_command_then_recovers(monkeypatch):
    from flexarm_nodes.planning.sqp import SqpResult

    p = planner()
    p.set_goal([0.5, 0.0, 0.5])
    solve = p._sqp.solve
    n, K = 3, p.settings.horizon
    monkeypatch.setattr(p._sqp, 'solve', lambda *a, **k: SqpResult(
        'failed', np.full((K + 1, n), np.nan), np.full((K, n), np.nan), np.nan, 1, 40, False,
        'QP not converged, rows violated by 1.0e+02'))
    res = p.step(np.array([0.0, 0.0, 0.0]))
    assert res.status == 'failed' and res.safe and 'violated' in res.message
    assert np.all(np.isfinite(res.u0)) and np.all(res.u0 == 0.0)
    monkeypatch.setattr(p._sqp, 'solve', solve)
    res = p.step(np.array([0.0, 0.0, 0.0]))
    assert res.status == 'ok' and not res.safe


def test_goal_jump_keeps_iterating_from_the_warm_start():
    p = planner()
    q0, goal = experiment(2)
    p.set_goal(goal)
    q = q0.copy()
    for _ in range(5):
        q = q + p.settings.dt * p.step(q).u0
    u_prev = p.u_prev.copy()
    p.set_goal(q0)                                  # reverse: the warm plan is far off
    jumped = p.step(q)
    fresh = planner()
    fresh.reset(u_prev)
    fresh.set_goal(q0)
    np.testing.assert_allclose(jumped.u0, fresh.step(q).u0, atol=1e-4)
