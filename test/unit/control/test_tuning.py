"""Tuning helpers: configuration of highest controllability, joint/plane pairs, GA run."""
import numpy as np
import pytest

from flexarm_nodes.control.cascade import LimitSettings, PiSettings
from flexarm_nodes.control.closed_loop import RunSpec
from flexarm_nodes.control.tuning import (
    GaSettings,
    best_configuration,
    move_reference,
    tune_strain_gains,
    tuning_pairs,
)
from flexarm_nodes.models.registry import build_plant


def test_tudora3_tunes_at_q2_zero_with_seed_002_pairs():
    plant = build_plant('tudora3')
    q = best_configuration(plant)
    assert abs(np.cos(q[1])) == pytest.approx(1.0)
    assert q == pytest.approx([0.0, 0.0, 0.0])
    # k_{1,1} (joint 1 on plane 1) and k_{3,2} (joint 3 on plane 2), as in [EAMPC] Table 1
    assert tuning_pairs(plant, q) == ((0, 0), (2, 1))


def test_move_reference_is_a_trapezoid_within_the_acceleration_limit():
    mu = move_reference(3, [0, 2], 0.3, 1.0, 1.0)
    t = np.arange(0, 1.2, 0.001)
    v = np.array([mu(x) for x in t])
    assert np.max(v[:, 0]) == pytest.approx(0.3)
    assert np.all(v[:, 1] == 0)
    assert np.max(np.abs(np.diff(v[:, 0]))) <= 1.0 * 0.001 + 1e-12
    assert np.all(v[t >= 1.0] == 0)


def test_ga_improves_on_zero_gains_for_piezo_link():
    plant = build_plant('piezo_link')
    res = tune_strain_gains(plant, RunSpec(duration=2.0, pi=PiSettings(bandwidth_hz=10.0),
                                           limits=LimitSettings(acceleration_max=(5.0,))),
                            k_max=0.005, ga=GaSettings(population=4, generations=1),
                            move_time=0.6)
    assert res.pairs == ((0, 0),)
    assert res.fitness <= res.baseline_fitness
    assert res.evaluations == 1 + 4 + 2 + 1
