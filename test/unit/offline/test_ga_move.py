"""The [OptPZT] move problem: fitness parts, constraints of the optimised move, bad specs."""
import numpy as np
import pytest

from flexarm_nodes.models.registry import build_plant
from flexarm_nodes.offline.batch_sim import LoopSpec
from flexarm_nodes.offline.ga_move import FitnessSpec, MoveProblem
from flexarm_nodes.offline.knot_move import KnotMove, MoveSpecError
from flexarm_nodes.offline.optimisers import GaSettings, run_ga


@pytest.fixture(scope='module')
def plant():
    return build_plant('piezo_link')


@pytest.fixture(scope='module')
def problem(plant):
    return MoveProblem(plant, KnotMove(n_knots=4), loop=LoopSpec(pzt=True))


def test_fitness_is_the_weighted_sum_of_its_parts(plant):
    D = np.array([np.zeros(4), [0.02, 0.03, -0.01, -0.02]])
    a = MoveProblem(plant, KnotMove(n_knots=4), FitnessSpec(w_move=1.0, w_residual=0.0))
    b = MoveProblem(plant, KnotMove(n_knots=4), FitnessSpec(w_move=0.0, w_residual=1.0))
    c = MoveProblem(plant, KnotMove(n_knots=4), FitnessSpec(w_move=0.3, w_residual=2.0))
    pa, pb, pc = a.parts(D), b.parts(D), c.parts(D)
    np.testing.assert_allclose(pa.total, pa.move, rtol=1e-12)
    np.testing.assert_allclose(pb.total, pb.residual, rtol=1e-12)
    np.testing.assert_allclose(pc.total, 0.3 * pa.move + 2.0 * pb.residual, rtol=1e-12)
    assert c.quintic_fitness == pytest.approx(pc.total[0])


def test_batch_and_one_at_a_time_fitness_agree(problem):
    D = np.random.default_rng(0).uniform(-0.05, 0.05, (5, 4))
    np.testing.assert_allclose(problem.fitness(D), problem.fitness_one_at_a_time(D),
                               rtol=1e-12)


def test_acceleration_excess_is_penalised(plant):
    p = MoveProblem(plant, KnotMove(n_knots=4), FitnessSpec(acceleration_limit=40.0,
                                                             deviation_bound=1.0))
    parts = p.parts(np.array([np.zeros(4), [0.5, 0.5, -0.5, -0.5]]))
    assert parts.feasible[0] and parts.penalty[0] == 0.0     # quintic peak 36.3 rad/s²
    assert not parts.feasible[1] and parts.penalty[1] > 0.0


def test_the_optimised_move_meets_its_constraints_and_beats_the_quintic(problem):
    lo, hi = problem.bounds
    r = run_ga(problem.fitness, lo, hi, GaSettings(population=12, generations=6),
               seed_individuals=np.zeros((1, 4)))
    assert r.fitness <= problem.quintic_fitness
    parts = problem.parts(r.x[None])
    assert parts.feasible[0]
    assert parts.peak_acceleration[0] <= problem.spec.acceleration_limit
    assert parts.peak_voltage[0] <= 150.0
    assert np.all(np.abs(r.x) <= problem.spec.deviation_bound)
    traj = problem.trajectory(r.x)
    assert traj.positions[0, 0] == 0.0
    assert traj.positions[-1, 0] == pytest.approx(problem.move.q_goal)
    assert np.max(np.abs(traj.accelerations)) <= problem.spec.acceleration_limit
    t, res = problem.response(r.x, horizon=2.0)
    assert np.max(np.abs(res.voltage)) <= 150.0


def test_settling_of_the_quintic_is_finite(problem):
    assert 0.0 < problem.settling(np.zeros(4), horizon=8.0) < 8.0


@pytest.mark.parametrize('bad, match', [
    (dict(w_move=-1.0), 'w_move'), (dict(w_move=0.0, w_residual=0.0), 'at least one'),
    (dict(acceleration_limit=0.0), 'acceleration_limit'),
    (dict(residual_window=float('nan')), 'residual_window'),
    (dict(penalty_weight=True), 'penalty_weight')])
def test_bad_fitness_specs_are_rejected(bad, match):
    with pytest.raises(MoveSpecError, match=match):
        FitnessSpec(**bad)


def test_bad_deviations_are_rejected(problem):
    with pytest.raises(MoveSpecError, match=r'expected \(population, 4\)'):
        problem.fitness(np.zeros((2, 3)))
    with pytest.raises(MoveSpecError, match='non-finite'):
        problem.fitness(np.full((1, 4), np.inf))


def test_an_infeasible_quintic_is_penalised_on_the_unpenalised_scale(plant):
    p = MoveProblem(plant, KnotMove(n_knots=4), FitnessSpec(acceleration_limit=30.0,
                                                             penalty_weight=1.0))
    parts = p.parts(np.zeros((1, 4)))
    excess = parts.peak_acceleration[0] / 30.0 - 1.0
    assert parts.penalty[0] == pytest.approx(p.penalty_scale * excess)
    assert p.quintic_fitness == pytest.approx(p.penalty_scale * (1.0 + excess))
