"""The joint box relaxed along the fastest stop (closed forms) and restarts from any state:
a planner built or reset while the arm is mid-move, inside or outside its box, solves at once
and reaches the goal."""
import numpy as np
import pytest

from flexarm_nodes.planning import closed_loop
from flexarm_nodes.planning.mpc import MpcPlanner
from flexarm_nodes.planning.recovery import relaxed_box, stopping_path
from flexarm_nodes.planning.reference import planner_chain
from flexarm_nodes.planning.settings import MpcSettings

S = MpcSettings()
GOAL = np.array([1.5708, -0.7854, 1.5708])      # the reported move's goal


@pytest.fixture(scope='module')
def planners():
    chain = planner_chain('tudora3')
    return {name: MpcPlanner(MpcSettings(solver=name), chain).setup()
            for name in ('sqp', 'fatrop')}


def test_stopping_path_decelerates_at_a_max_and_stops_after_the_closed_form_distance():
    x, u = stopping_path(S, [0.0, 1.0, 2.0], [0.5, -0.25, 0.0])
    # u_k = 0.5 − 0.05 (k + 1): zero from k = 9 on; distance Δt Σ u_k = 0.05 · 2.25
    np.testing.assert_allclose(u[:3, 0], [0.45, 0.40, 0.35])
    assert np.all(u[9:, 0] == 0.0) and np.all(u[:, 2] == 0.0)
    np.testing.assert_allclose(x[-1], [0.1125, 1.0 - 0.05 * 0.5, 2.0])
    du = np.diff(np.vstack([[0.5, -0.25, 0.0], u]), axis=0)
    assert np.all(np.abs(du) <= S.dt * np.asarray(S.a_max) + 1e-12)


def test_stopping_path_starts_from_at_most_u_max():
    _, u = stopping_path(S, [0.0, 0.0, 0.0], [6.8, -6.8, 0.0])
    np.testing.assert_allclose(u[0], [0.45, -0.45, 0.0])


def test_relaxed_box_is_the_box_when_the_stop_stays_inside():
    lo, hi = relaxed_box(S, [0.0, -0.8, 1.5], [0.5, 0.5, -0.5])
    np.testing.assert_array_equal(lo, np.tile(S.x_min, (S.horizon + 1, 1)))
    np.testing.assert_array_equal(hi, np.tile(S.x_max, (S.horizon + 1, 1)))


def test_relaxed_box_contains_a_start_outside_and_the_overshoot_of_the_stop():
    lo, hi = relaxed_box(S, [3.2, 0.75, -2.7], [0.0, 0.5, 0.0])
    assert hi[0, 0] == 3.2 and np.all(hi[:, 0] == 3.2)          # joint 1 beyond x_max
    assert lo[0, 2] == -2.7 and np.all(lo[:, 2] == -2.7)        # joint 3 below x_min
    np.testing.assert_allclose(hi[-1, 1], 0.75 + 0.1125)         # joint 2 cannot stop by 0.8
    assert np.all(lo[:, :2] == np.asarray(S.x_min)[:2])         # the other sides unchanged


STARTS = {
    'mid-move inside the box': [0.0, -0.7854, 1.5708],
    'joint 2 beyond 0.8 rad': [0.0, 0.95, 1.5708],
    'joint 1 beyond x_max': [3.2, -0.7854, 1.5708],
    'joint 3 below x_min': [0.0, -0.7854, -2.8],
    'q2 saddle': [0.0, -np.pi / 2, 1.5708],
}
VELOCITIES = {'at rest': [0.0, 0.0, 0.0], 'moving 0.5 rad/s': [0.5, 0.5, -0.5],
              'whipping 6.8 rad/s': [6.8, -3.0, 3.0]}


@pytest.mark.parametrize('v', VELOCITIES.values(), ids=VELOCITIES.keys())
@pytest.mark.parametrize('q0', STARTS.values(), ids=STARTS.keys())
def test_restart_from_any_state_solves_at_once_and_reaches_the_goal(planners, q0, v):
    """The report: a restarted planner failed every sample (QP rows violated by the
    distance of q to its box) and, commanding zero, never left that state."""
    p = planners['sqp']
    run = closed_loop.run(p, q0, GOAL, 16.0, velocity0=v)
    assert run.statuses[0] == 'ok' and all(st == 'ok' for st in run.statuses)
    assert not np.isnan(run.reached_at)
    u_prev = np.clip(v, -0.5, 0.5)                 # the first command continues from v
    du = np.diff(np.vstack([u_prev, run.u]), axis=0)
    assert np.all(np.abs(du) <= S.dt * np.asarray(S.a_max) + 1e-9)
    assert np.all(np.abs(run.u) <= np.asarray(S.u_max) + 1e-12)
    assert np.all(np.isfinite(run.u))


@pytest.mark.parametrize('q0', [STARTS['joint 2 beyond 0.8 rad'], STARTS['joint 1 beyond x_max']])
def test_nlp_solver_restart_outside_the_box_reaches_the_goal(planners, q0):
    run = closed_loop.run(planners['fatrop'], q0, GOAL, 16.0, velocity0=[0.5, 0.5, -0.5])
    assert all(st in ('ok', 'max_iter') for st in run.statuses)
    assert not np.isnan(run.reached_at)


def test_plan_from_outside_the_box_heads_back_and_keeps_the_relaxed_box(planners):
    p = planners['sqp']
    p.reset()
    p.set_goal(GOAL)
    q = np.array([0.0, 0.95, 1.5708])
    res = p.step(q)
    lo, hi = relaxed_box(S, q, np.zeros(3))
    assert res.ok and np.all(res.x >= lo - 1e-7) and np.all(res.x <= hi + 1e-7)
    assert res.u0[1] < 0.0                          # joint 2 moves back into its box
    np.testing.assert_allclose(res.x[0], q)
