"""First-passage decay of an isolated disturbance response (metrics/decay.py), against the
closed form of a damped sinusoid a e^{−σt} sin ωt: T_f = T/4 + ln(1/f)/σ (its first peak a₀
at a quarter period T/4) to within half a period."""
from __future__ import annotations

import math

import numpy as np
import pytest

from flexarm_nodes.metrics.decay import isolated_decay

F_HZ = 4.0
DT = 0.002


def _damped(sigma: float, amplitude: float = 50.0, duration: float = 6.0):
    t = np.arange(0.0, duration, DT)
    return t, amplitude * np.exp(-sigma * t) * np.sin(2 * math.pi * F_HZ * t)


@pytest.mark.parametrize('sigma', [1.0, 2.0, 4.0])
def test_decay_time_and_rate_of_a_damped_sinusoid_match_the_closed_form(sigma):
    t, d = _damped(sigma)
    r = isolated_decay(t, d, 0.0, 0.1, window=1.0 / F_HZ)
    # |d| falls below 10 % of its first peak (t = T/4) ln(10)/σ after that peak; the last
    # crossing is up to half a period earlier
    expected = 0.25 / F_HZ + math.log(10.0) / sigma
    assert expected - 0.5 / F_HZ <= r.decay_time_s <= expected + DT
    assert r.decay_rate == pytest.approx(sigma, rel=0.1)
    assert r.peak == pytest.approx(50.0 * math.exp(-sigma * 0.25 / F_HZ), rel=0.02)


def test_a_later_difference_in_the_motion_does_not_count_as_the_hit_decaying_later():
    t, d = _damped(2.0)
    bump = 8.0 * np.exp(-((t - 4.5) / 0.3) ** 2) * np.sin(2 * math.pi * 1.0 * t)
    clean = isolated_decay(t, d, window=0.25)
    late = isolated_decay(t, d + bump, window=0.25)
    assert late.decay_time_s == pytest.approx(clean.decay_time_s, abs=DT)


def test_a_response_that_never_falls_below_the_fraction_has_infinite_decay_time():
    t = np.arange(0.0, 3.0, DT)
    r = isolated_decay(t, 10 * np.sin(2 * math.pi * F_HZ * t), window=0.25)
    assert math.isinf(r.decay_time_s) and r.decay_rate == pytest.approx(0.0, abs=0.05)


def test_the_hit_time_shifts_the_clock():
    t, d = _damped(2.0, duration=8.0)
    shifted = np.r_[np.zeros(500), d[:-500]]          # the hit 1 s later
    a = isolated_decay(t, d, 0.0, window=0.25)
    b = isolated_decay(t, shifted, 1.0, window=0.25)
    assert b.decay_time_s == pytest.approx(a.decay_time_s, abs=DT)


@pytest.mark.parametrize('kw, words', [({'fraction': 1.0}, 'fraction = 1.0'),
                                       ({'window': 0.0}, 'window = 0.0 s')])
def test_bad_arguments_name_the_value(kw, words):
    t, d = _damped(1.0)
    with pytest.raises(ValueError, match=words):
        isolated_decay(t, d, **kw)
