"""Run metrics against closed forms of an exponentially decaying residual."""
from __future__ import annotations

import numpy as np
import pytest

from flexarm_msgs_py.values import Level, StatusEntry
from flexarm_nodes.metrics.run_metrics import (
    motion_end,
    residual_peak,
    rms_after,
    run_metrics,
    settling_time,
    solve_time_stats,
    status_events,
)
from flexarm_nodes.metrics.series import Series


def _residual(t, t_end=1.0, amp=100.0, sigma=0.5, f=4.0, offset=5.0):
    tau = np.clip(t - t_end, 0, None)
    return offset + np.where(t >= t_end, amp * np.exp(-sigma * tau) * np.cos(2 * np.pi * f * tau),
                             0.0)


def test_settling_time_matches_envelope_closed_form():
    t = np.arange(0, 40, 0.001)
    x = _residual(t)
    ts = settling_time(t, x, 1.0, 1.0, offset=5.0)
    # envelope 100 e^{-0.5 τ} = 1 at τ = ln(100)/0.5 = 9.21 s; the last crossing is a peak
    # of the cosine just before that
    assert ts == pytest.approx(np.log(100) / 0.5, abs=0.13)
    assert residual_peak(t, x, 1.0, 5.0) == pytest.approx(100.0, rel=1e-6)
    assert settling_time(t[:5000], x[:5000], 1.0, 1.0, 5.0) is None


def test_rms_of_decay_and_motion_end():
    t = np.arange(0, 60, 0.0005)
    x = _residual(t, offset=0.0)
    # ∫ A² e^{-2στ} cos² dτ ≈ A²/(4σ) over the record of length L
    expected = np.sqrt(100**2 / (4 * 0.5) / (60 - 1.0))
    assert rms_after(t, x, 1.0, 0.0) == pytest.approx(expected, rel=0.01)
    speeds = np.where(t < 1.0, 0.5, 0.0)[:, None]
    assert motion_end(t, speeds) == pytest.approx(1.0, abs=1e-3)


def test_status_solve_times_and_events():
    status = [(0.1 * k, [StatusEntry('mpc', Level.OK, 'ok', values={'solve_time_ms': str(k)})])
              for k in range(1, 101)]
    status.append((11.0, [StatusEntry('mpc', Level.WARN, 'goal rejected: q2 out of range')]))
    s = solve_time_stats(status)
    assert s['n'] == 100 and s['median_ms'] == pytest.approx(50.5) and s['max_ms'] == 100
    assert status_events(status) == ['11.000 s: mpc: goal rejected: q2 out of range']


def test_run_metrics_on_two_joint_run_gives_controllability():
    t = np.arange(0, 5, 0.01)
    joints = Series(t, np.column_stack([0 * t, np.full_like(t, np.pi / 3), 0 * t, 0 * t]),
                    ('j1.position', 'j2.position', 'j1.velocity', 'j2.velocity'))
    strain = Series(t, _residual(t, 0.0, 10.0)[:, None], ('g',))
    m = run_metrics(strain, joints, None, [])
    assert m.controllability_mean == pytest.approx(0.5)
    assert m.channels[0].residual_peak == pytest.approx(10.0, rel=0.05)
