"""Online settling of the strain after a move (flexarm_nodes/metrics/settle_watch.py) on a
damped oscillation about an offset, whose settling time and peak are known in closed form."""
from __future__ import annotations

import math

import numpy as np
import pytest

from flexarm_nodes.errors import ConfigError
from flexarm_nodes.metrics.settle_watch import SettleWatch

F, ZETA, A, OFFSET = 4.0, 0.03, 50.0, 7.0     # Hz, -, µε, µε
T_END, DT = 2.0, 0.002


def decay(t):
    """A e^{−στ} cos(ω_d τ) about OFFSET after T_END (τ = t − T_END)."""
    w = 2 * math.pi * F
    sigma, wd = ZETA * w, w * math.sqrt(1 - ZETA**2)
    tau = t - T_END
    return OFFSET + A * np.exp(-sigma * tau) * np.cos(wd * tau), sigma


def feed(watch, t_stop, gauges=1):
    t = np.arange(0.0, t_stop, DT)
    x, _ = decay(t)
    for ti, xi in zip(t, x):
        if watch.add(float(ti), [xi] * gauges):
            return float(ti)
    return None


def test_settles_when_the_envelope_enters_the_band():
    eps = 1.0
    watch = SettleWatch(('root_gauge',), T_END, threshold=eps, hold=1.0)
    t_settled = feed(watch, 60.0)
    _, sigma = decay(np.array([0.0]))
    t_env = math.log(A / eps) / sigma          # the envelope A e^{−στ} reaches ε
    assert t_settled is not None
    r = watch.result()
    # the last excursion beyond ε is a peak of |cos| within half a period before t_env
    assert t_env - 0.5 / F - DT <= r.settling_time <= t_env + DT
    assert t_settled >= T_END + r.settling_time          # a whole hold inside the band
    assert r.residual_peak == pytest.approx(A, abs=0.5)   # the first peak, about the offset
    assert r.offsets[0] == pytest.approx(OFFSET, abs=eps)
    assert r.settling_gauge == r.peak_gauge == 'root_gauge'


def test_not_settled_before_a_whole_hold_after_the_move():
    watch = SettleWatch(('g1', 'g2'), T_END, threshold=100.0, hold=1.0)  # always in band
    assert feed(watch, T_END + 0.5, gauges=2) is None
    assert watch.result().settling_time is None
    assert feed(SettleWatch(('g',), T_END, threshold=100.0, hold=1.0), 4.0) == \
        pytest.approx(T_END + 1.0, abs=0.06)


def test_samples_before_the_move_end_and_bad_samples_are_ignored():
    watch = SettleWatch(('g',), T_END, threshold=1.0, hold=0.5)
    watch.add(0.5, [1e6])                    # before t_end
    watch.add(T_END + 0.1, [math.nan])       # non-finite
    watch.add(T_END + 0.1, [1.0, 2.0])       # wrong size
    watch.add(T_END + 0.2, [3.0])
    watch.add(T_END + 0.2, [9.0])            # not later than the previous one
    r = watch.result()
    assert r.residual_peak == 0.0 and r.offsets == (3.0,)


@pytest.mark.parametrize('kwargs,message', [
    ({'threshold': 0.0}, 'threshold 0.0 µε'), ({'hold': 0.0}, r'hold 0.0 s: expected a value '
                                                               r'in \(0, 60\] s')])
def test_bad_settings(kwargs, message):
    with pytest.raises(ConfigError, match=message):
        SettleWatch(('g',), 0.0, **kwargs)
