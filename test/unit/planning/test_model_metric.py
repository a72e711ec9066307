"""Model-based controllability metric from the tudora3 linearisation, and its closed loop."""
import numpy as np
import pytest

from flexarm_nodes.models.registry import build_plant
from flexarm_nodes.planning import closed_loop
from flexarm_nodes.planning.model_metric import ModelMetric
from flexarm_nodes.planning.mpc import MpcPlanner
from flexarm_nodes.planning.reference import experiment, planner_chain
from flexarm_nodes.planning.settings import MpcSettings
from flexarm_studies import vibration_study as vs


@pytest.fixture(scope='module')
def plant():
    return build_plant('tudora3')


@pytest.fixture(scope='module')
def metric(plant):
    return ModelMetric.from_plant(plant, MpcSettings(), points=13)


def test_pairs_and_fit(metric):
    assert metric.pairs == ((0, 0),)          # joint 1 on plane 1, as eq. (20)
    assert metric.fit_error < 0.02


def test_straight_arm_follows_cos_q2_and_bent_forearm_does_not(metric):
    s = [metric.value([0.0, q2, 0.0])[0, 0] for q2 in (0.0, -np.pi / 4, -np.pi / 2)]
    assert s[0] > 0.95 and abs(s[1] - np.cos(np.pi / 4)) < 0.06 and abs(s[2]) < 0.02
    bent = metric.value([0.0, -np.pi / 2, np.pi / 2])[0, 0]
    assert 0.1 < bent < 0.2                   # coupling the geometric metric misses
    assert metric.value([0.0, -2.6, 0.0])[0, 0] < 0      # sign flipped past −π/2


def test_signed_metric_leaves_the_saddle_upwards(metric):
    q0, goal = experiment(3)
    p = MpcPlanner(MpcSettings(metric='model'), planner_chain(), metric.function()).setup()
    run = closed_loop.run(p, q0, goal, 3.0)
    assert run.q[:, 1].max() > -1.2           # towards cos q2 > 0, where k11 damps


def test_geometric_cold_start_tie_break_leaves_upwards():
    q0, goal = experiment(3)
    run = closed_loop.run(MpcPlanner(MpcSettings(), planner_chain()).setup(), q0, goal, 2.0)
    assert run.q[-1, 1] > -np.pi / 2 + 0.3


def test_aware_planning_damps_a_plane1_disturbance_faster(plant):
    q0, goal = experiment(3)
    out = {}
    for beta in (0.0, 1.5):
        p = MpcPlanner(MpcSettings(beta=beta), planner_chain()).setup()
        out[beta] = vs.disturbance_response(p, plant, q0, goal, 3.0)
    assert out[1.5].settling_time < out[0.0].settling_time - 0.3
    assert out[1.5].rms < out[0.0].rms
