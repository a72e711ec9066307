"""Modes to shape for: a plant's linearisation, an identify YAML, start/goal pairing
(flexarm_nodes/offline/shaper_modes.py)."""
from __future__ import annotations

import numpy as np
import pytest

from flexarm_nodes.metrics.modal_id import ModeEstimate, modes_yaml
from flexarm_nodes.models.registry import build_plant
from flexarm_nodes.offline.errors import ShaperError
from flexarm_nodes.offline.shaper_modes import (
    Mode,
    distinct_modes,
    identified_modes,
    modes_near,
    plant_modes,
    pose_pair_modes,
    shaper_for_identified_move,
    shaper_for_modes,
    shaper_for_move,
)
from flexarm_nodes.offline.shapers import residual


@pytest.fixture(scope='module')
def tudora3():
    return build_plant('tudora3')


def test_plant_modes_are_the_clamped_linearised_modes(tudora3):
    q = np.array([0.2, 0.6, -0.4])
    modes = plant_modes(tudora3, q)
    hz, _phi = tudora3.linearize(q).clamped_modes()
    assert len(modes) == tudora3.n_report
    np.testing.assert_allclose([m.frequency_hz for m in modes], hz[:len(modes)])
    assert all(0 < m.damping_ratio < 0.5 for m in modes)
    assert modes[0].joint_positions == tuple(q)
    with pytest.raises(ShaperError, match='expected 3 finite joint positions'):
        plant_modes(tudora3, [0.0, 0.0])


def test_a_move_shaper_cancels_the_linearised_modes_at_start_and_goal(tudora3):
    q0, q1 = np.zeros(3), np.array([0.5, 0.8, -0.5])
    s = shaper_for_move('ZVD', tudora3, q0, q1)
    for q in (q0, q1):
        for m in plant_modes(tudora3, q):
            assert residual(s, m.frequency_hz, m.damping_ratio) < 2.0


def test_pose_pairing_uses_the_mean_when_close_and_both_when_apart():
    a = [Mode(10.0, 0.02), Mode(30.0, 0.01)]
    b = [Mode(10.4, 0.04), Mode(40.0, 0.01)]
    modes = pose_pair_modes(a, b, merge_spread=0.05)
    assert [m.frequency_hz for m in modes] == [pytest.approx(10.2), 30.0, 40.0]
    assert modes[0].damping_ratio == pytest.approx(0.03)
    s = shaper_for_modes('ZV', modes)
    assert s.name == 'ZV*ZV*ZV' and len(s.modes) == 3
    with pytest.raises(ShaperError, match='start has 2 modes, goal 1'):
        pose_pair_modes(a, b[:1])


def _doc():
    est = [ModeEstimate('root_gauge', (0.3,), 3.9, 0.023, 3.899, 40.0, 0.5, 4.0, 0.05),
           ModeEstimate('root_gauge', (1.0,), 3.95, 0.021, 3.949, 80.0, 5.0, 4.0, 0.05),
           ModeEstimate('tip_gauge', (1.0,), 24.4, 0.01, 24.39, 5.0, 5.0, 4.0, 0.05)]
    return modes_yaml(est, 'run.mcap')


def test_identify_documents_give_modes_and_the_same_mode_is_merged():
    modes = identified_modes(_doc())
    assert [m.frequency_hz for m in modes] == [3.9, 3.95, 24.4]
    assert modes[2].label == 'tip_gauge' and modes[2].joint_positions == (1.0,)
    merged = distinct_modes(modes)
    assert [round(m.frequency_hz, 3) for m in merged] == [3.925, 24.4]
    assert merged[0].damping_ratio == pytest.approx(0.022)
    assert merged[0].label == 'root_gauge'


@pytest.mark.parametrize('mutate, message', [
    (lambda d: d.pop('identified_modes'), 'no identified_modes mapping'),
    (lambda d: d['identified_modes'].update(modes=[]), 'expected a non-empty list'),
    (lambda d: d['identified_modes']['modes'][1].pop('frequency_hz'),
     'modes[1]: missing frequency_hz'),
    (lambda d: d['identified_modes']['modes'][0].update(frequency_hz=-2.0),
     'modes[0]: frequency_hz = -2.0 outside'),
    (lambda d: d['identified_modes']['modes'][2].update(damping_ratio='low'),
     "modes[2]: damping_ratio = 'low' outside [0, 0.99]"),
    (lambda d: d['identified_modes']['modes'][0].update(joint_positions='up'),
     'joint_positions must be a list of numbers'),
])
def test_malformed_identify_documents_are_rejected_naming_the_entry(mutate, message):
    doc = _doc()
    mutate(doc)
    with pytest.raises(ShaperError) as err:
        identified_modes(doc)
    assert message in str(err.value)


def test_identified_modes_at_the_nearest_resting_pose_shape_a_move():
    modes = identified_modes(modes_yaml([
        ModeEstimate('gauge1', (-0.5, -0.5, -0.5), 2.594, 0.0107, 2.59, 9.0, 0.5, 4.0, 0.05),
        ModeEstimate('gauge2', (-0.5, -0.5, -0.5), 3.923, 0.0102, 3.92, 9.0, 0.5, 4.0, 0.05),
        ModeEstimate('gauge1', (0.3, 0.3, 0.3), 2.579, 0.0102, 2.58, 9.0, 6.0, 4.0, 0.05),
        ModeEstimate('gauge2', (0.3, 0.3, 0.3), 4.035, 0.0100, 4.03, 9.0, 6.0, 4.0, 0.05),
    ], 'run.mcap'))
    near = modes_near(modes, [0.2, 0.4, 0.3])
    assert [m.frequency_hz for m in near] == [2.579, 4.035]
    s = shaper_for_identified_move('ZVD', modes, [-0.5] * 3, [0.3] * 3)
    assert len(s.modes) == 2          # both modes within 5 % between the poses: the means
    for m in modes:
        assert residual(s, m.frequency_hz, m.damping_ratio) < 1.0
    with pytest.raises(ShaperError, match='no identified pose with 2 joint positions'):
        modes_near(modes, [0.0, 0.0])
