"""Where a disturbance enters fem_link (`control/disturbance_inputs.py`) and its routing
through the in-process closed loop (`RunSpec.excitation_input`)."""
from __future__ import annotations

import numpy as np
import pytest

from flexarm_nodes.control.cascade import LawSettings
from flexarm_nodes.control.closed_loop import RunSpec, run_closed_loop
from flexarm_nodes.control.disturbance_inputs import design_model, disturbance_vector
from flexarm_nodes.models.registry import build_plant


@pytest.fixture(scope='module')
def plant():
    return build_plant('fem_link')


def test_vectors_are_the_hub_column_the_pzt_column_and_the_tip_row(plant):
    lm = plant.linearize()
    hub = disturbance_vector(plant, lm, 'joint_torque')
    pzt = disturbance_vector(plant, lm, 'pzt')
    tip = disturbance_vector(plant, lm, 'tip_force')
    assert hub[0] == 1.0 and not np.any(hub[1:])                 # N·m on θ only
    assert pzt[0] == 0.0 and np.count_nonzero(pzt) == 2           # a moment pair, internal
    assert pzt.sum() == pytest.approx(0.0, abs=1e-15)
    # N·m per volt: E_p d31 b (t + t_p) of config/robots/fem_link.yaml
    assert abs(pzt).max() == pytest.approx(6.1e10 * 1.71e-10 * 0.03 * (0.006 + 0.0005))
    # a unit tip force: (r + L) N·m on the hub, 1 N on the tip deflection
    assert tip[0] == pytest.approx(0.02 + 0.85)
    assert np.count_nonzero(tip) == 2 and tip.max() == 1.0


def test_bad_input_names_the_value_and_the_accepted_ones(plant):
    with pytest.raises(ValueError, match=r"'hub'.*joint_torque, pzt, tip_force"):
        disturbance_vector(plant, plant.linearize(), 'hub')
    with pytest.raises(ValueError, match=r'shape \(3,\)'):
        design_model(plant.linearize(), np.ones(3))


def test_design_model_replaces_only_the_joint_column(plant):
    lm = plant.linearize()
    b = disturbance_vector(plant, lm, 'tip_force')
    dm = design_model(lm, b)
    assert np.array_equal(dm.B[:, 0], b) and np.array_equal(dm.B[:, 1], lm.B[:, 1])
    assert np.array_equal(dm.M, lm.M)


def _tip_accel(plant, where, d, duration=0.2):
    res = run_closed_loop(plant, RunSpec(duration=duration, pi_enabled=False,
                                         excitation=lambda t: np.array([d]),
                                         excitation_input=where))
    return res


@pytest.mark.parametrize('where, amount', [('pzt', 70.0), ('tip_force', 0.2)])
def test_a_step_enters_where_it_is_named_and_is_linear(plant, where, amount):
    one = _tip_accel(plant, where, amount)
    two = _tip_accel(plant, where, 2 * amount)
    a1, a2 = (r.accel[:, 1] - r.accel[0, 1] for r in (one, two))
    assert np.max(np.abs(a1)) > 1.0                             # m/s², far above the noise
    # linear plant from rest: twice the input, twice the response (within the sensor noise,
    # 0.02 m/s² std per sample, seeded alike)
    assert np.max(np.abs(a2 - 2 * a1)) < 0.03 * np.max(np.abs(a2)) + 0.2
    assert not np.any(one.torque) and not np.any(one.pzt)        # not in the commands


def test_a_pzt_disturbance_does_not_turn_the_hub_a_tip_force_does(plant):
    pzt = _tip_accel(plant, 'pzt', 10.0)
    tip = _tip_accel(plant, 'tip_force', 0.01)
    # momentum: an internal moment pair leaves the hub's angle small compared with the
    # elastic motion; a tip force turns the arm about the hub
    assert abs(tip.q[-1, 0]) > 10 * abs(pzt.q[-1, 0])


def test_the_estimator_model_needs_the_torque_unknown_and_the_loop_off(plant):
    with pytest.raises(ValueError, match='pi_enabled=False'):
        run_closed_loop(plant, RunSpec(duration=0.01, excitation=lambda t: np.zeros(1),
                                       excitation_input='pzt',
                                       law=LawSettings(law='lqr_hybrid')))
