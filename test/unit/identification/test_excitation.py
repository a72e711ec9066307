"""excitation.py: rest-to-rest Fourier series inside the limits, cond(W_b) lowered."""
from __future__ import annotations

import numpy as np
import pytest

from flexarm_nodes.identification.errors import IdentificationError
from flexarm_nodes.identification.excitation import (
    ExcitationSettings,
    design_excitation,
    limit_box,
    sample,
)


@pytest.fixture(scope='module')
def designed(reg, base, ind6):
    start = np.asarray(ind6.spec.poses['p1'])
    box = limit_box(start, ind6.position_limits, ind6.planner_velocity_limits,
                    ind6.planner_acceleration_limits, 1.0)
    s = ExcitationSettings(iterations=4, cond_samples=60, grid=200)
    return start, box, design_excitation(reg, base, start, box, s)


def test_the_excitation_stays_inside_every_limit(designed):
    start, box, res = designed
    assert res.inside
    _, q, qd, qdd = sample(res.trajectory, 2, 500.0)     # 5x finer than the design grid
    slack = 1.02                                      # between grid points
    assert np.all(q >= box.position[:, 0] - 1e-3) and np.all(q <= box.position[:, 1] + 1e-3)
    assert np.all(np.abs(qd) <= box.velocity * slack)
    assert np.all(np.abs(qdd) <= box.acceleration * slack)


def test_the_excitation_starts_and_ends_at_rest_at_the_start_pose(designed):
    start, _, res = designed
    q, qd, qdd = res.trajectory.evaluate([0.0, res.trajectory.period, 2 * res.trajectory.period])
    assert np.max(np.abs(q - start)) < 1e-12
    assert np.max(np.abs(qd)) < 1e-12 and np.max(np.abs(qdd)) < 1e-12


def test_optimising_lowers_the_condition_number(designed):
    _, _, res = designed
    assert np.isfinite(res.start_condition)
    assert res.condition < res.start_condition


def test_a_start_outside_the_limits_is_refused(ind6):
    start = np.asarray(ind6.spec.poses['p1']).copy()
    start[1] = 2.5
    with pytest.raises(IdentificationError, match=r'start\[1\] = 2.5 rad: expected inside'):
        limit_box(start, ind6.position_limits, ind6.planner_velocity_limits,
                  ind6.planner_acceleration_limits, 1.0)


@pytest.mark.parametrize(('field', 'value', 'match'), (
    ('period', 0.1, r'period = 0.1: expected a number in \[1, 120\] s'),
    ('harmonics', 1, r'harmonics = 1: expected an integer in \[2, 20\]'),
    ('harmonics', 2.5, r'harmonics = 2.5: expected an integer'),
))
def test_settings_out_of_range_are_refused(field, value, match):
    with pytest.raises(IdentificationError, match=match):
        ExcitationSettings(**{field: value})
