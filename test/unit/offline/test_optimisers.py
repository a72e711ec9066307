"""GA and gradient optimiser on problems with a known optimum."""
import random

import numpy as np
import pytest

from flexarm_nodes.offline.knot_move import MoveSpecError
from flexarm_nodes.offline.optimisers import GaSettings, run_ga, run_gradient

CENTRE = np.array([0.3, -0.2, 0.1])


def bowl(X: np.ndarray) -> np.ndarray:
    return np.sum((X - CENTRE) ** 2, axis=1)


def test_ga_finds_the_minimum_of_a_shifted_bowl():
    calls = []

    def f(X):
        calls.append(len(X))
        return bowl(X)
    r = run_ga(f, -np.ones(3), np.ones(3), GaSettings(population=30, generations=40))
    np.testing.assert_allclose(r.x, CENTRE, atol=0.03)
    assert r.fitness == pytest.approx(float(bowl(r.x[None])[0]))
    assert len(r.history_best) == 41 and np.all(np.diff(r.history_best) <= 0)
    assert calls[0] == 30 and set(calls[1:]) == {28}      # whole generations, elite kept
    assert r.evaluations == sum(calls)


def test_ga_is_reproducible_and_leaves_the_random_state_alone():
    random.seed(5)
    before = random.random()
    random.seed(5)
    s = GaSettings(population=10, generations=5, seed=3)
    a = run_ga(bowl, -np.ones(3), np.ones(3), s)
    assert random.random() == before
    b = run_ga(bowl, -np.ones(3), np.ones(3), s)
    np.testing.assert_array_equal(a.x, b.x)


def test_ga_keeps_a_seed_individual_that_is_already_optimal():
    r = run_ga(bowl, -np.ones(3), np.ones(3), GaSettings(population=8, generations=3),
               seed_individuals=CENTRE[None])
    assert r.fitness == 0.0


def test_gradient_reaches_the_minimum_of_a_bowl_and_respects_the_box():
    r = run_gradient(bowl, -np.ones(3), np.ones(3), np.zeros(3))
    np.testing.assert_allclose(r.x, CENTRE, atol=1e-5)
    r = run_gradient(bowl, np.zeros(3), np.ones(3), np.full(3, 0.5))
    np.testing.assert_allclose(r.x, [0.3, 0.0, 0.1], atol=1e-5)


@pytest.mark.parametrize('bad, match', [
    (dict(population=3), 'population'), (dict(population=10, elite=10), 'elite'),
    (dict(crossover=1.5), 'crossover'), (dict(sigma=-1.0), 'sigma'),
    (dict(generations=-1), 'generations'), (dict(seed=True), 'seed')])
def test_bad_ga_settings_are_rejected(bad, match):
    with pytest.raises(MoveSpecError, match=match):
        GaSettings(**bad)


def test_bad_boxes_are_rejected():
    with pytest.raises(MoveSpecError, match='lower < upper'):
        run_ga(bowl, np.ones(3), np.ones(3))
    with pytest.raises(MoveSpecError, match='finite'):
        run_gradient(bowl, -np.ones(3), np.full(3, np.inf), np.zeros(3))
