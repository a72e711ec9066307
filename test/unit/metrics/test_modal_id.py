"""Free-decay identification against the closed form δ = A e^{−ζωt} cos(ω_d t + φ)."""
from __future__ import annotations

import numpy as np
import pytest

from flexarm_nodes.metrics.modal_id import fit_free_decay, identify_modes, rest_segments
from flexarm_nodes.metrics.series import Series


def _decay(fn, zeta, t, amp=50.0, offset=3.0, noise=0.05, seed=0):
    wn = 2 * np.pi * fn
    wd = wn * np.sqrt(1 - zeta**2)
    rng = np.random.default_rng(seed)
    return offset + amp * np.exp(-zeta * wn * t) * np.cos(wd * t + 0.4) + \
        noise * rng.standard_normal(t.size)


@pytest.mark.parametrize('fn, zeta', [(3.9, 0.023), (2.5, 0.01), (12.0, 0.05)])
def test_fit_recovers_frequency_and_damping(fn, zeta):
    t = np.arange(0, 6.0, 0.002)
    got = fit_free_decay(t, _decay(fn, zeta, t))
    assert got is not None
    assert got[0] == pytest.approx(fn, rel=0.005)
    assert got[1] == pytest.approx(zeta, rel=0.05)


def test_segments_follow_rest_periods_and_poses():
    t = np.arange(0, 10.0, 0.002)
    moving = (t < 0.5) | ((t > 5.0) & (t < 5.5))
    speed = np.where(moving, 1.0, 0.0)[:, None]
    pos = np.where(t < 5.0, 0.3, 1.0)
    assert [(t[a], round(t[b - 1], 3)) for a, b in rest_segments(t, speed, 1e-3, 1.0)] == \
        [(0.5, 5.0), (5.5, 9.998)]
    x = np.where(t < 5.0, _decay(3.9, 0.02, t - 0.5), _decay(3.9, 0.02, t - 5.5))
    x[moving] = 0.0
    joints = Series(t, np.column_stack([pos, speed[:, 0]]), ('j.position', 'j.velocity'))
    modes = identify_modes(Series(t, x[:, None], ('g',)), joints)
    assert sorted(round(m.joint_positions[0], 2) for m in modes) == [0.3, 1.0]
    assert all(m.frequency_hz == pytest.approx(3.9, rel=0.01) for m in modes)


def test_clipped_start_of_the_decay_is_skipped():
    t = np.arange(0, 8.0, 0.002)
    x = np.clip(_decay(3.9, 0.023, t, amp=300.0, offset=0.0), -100.0, 100.0)
    (m,) = identify_modes(Series(t, x[:, None], ('g',)))
    assert m.frequency_hz == pytest.approx(3.9, rel=0.01)
    assert m.damping_ratio == pytest.approx(0.023, rel=0.05)
