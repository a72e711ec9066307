"""The tip accelerometer's channels in run_metrics: residual peak and settling of a decaying
oscillation about gravity, against its closed form."""
from __future__ import annotations

import math

import numpy as np
import pytest

from flexarm_nodes.metrics.run_metrics import run_metrics
from flexarm_nodes.metrics.series import Series


def test_a_decaying_tip_oscillation_gives_its_closed_form_peak_and_settling():
    t = np.arange(0.0, 10.0, 0.002)
    sigma, f, a0, t_end = 1.0, 8.0, 2.0, 2.0
    osc = np.where(t >= t_end, a0 * np.exp(-sigma * (t - t_end)) *
                   np.cos(2 * math.pi * f * (t - t_end)), 0.0)
    accel = Series.from_rows(t.tolist(), np.column_stack([-9.81 + osc, 0 * t, 0 * t]).tolist(),
                             ('tip_accel.x', 'tip_accel.y', 'tip_accel.z'))
    joints = Series.from_rows(t.tolist(), np.column_stack([0 * t, np.where(t < t_end, 0.5, 0.0)]
                                                          ).tolist(), ('j.position', 'j.velocity'))
    m = run_metrics(None, joints, None, [], accel=accel, accel_threshold=0.1)
    x = next(c for c in m.channels if c.name == 'tip_accel.x')
    assert x.offset == pytest.approx(-9.81, abs=1e-4)      # the last 10 %: a tail of 2e-6
    assert x.residual_peak == pytest.approx(a0, rel=1e-3)
    # the envelope a0 e^{-σ t} falls below 0.1 at ln(20)/σ; the last crossing is within a period
    assert math.log(a0 / 0.1) / sigma - 1 / f <= x.settling_s <= math.log(a0 / 0.1) / sigma
