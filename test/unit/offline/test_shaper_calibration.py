"""Remaining vibration over a band of frequency error and the recommendation rule
(flexarm_nodes/offline/shaper_calibration.py)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from flexarm_nodes.offline.errors import ShaperError
from flexarm_nodes.offline.shaper_calibration import calibrate, remaining_curve
from flexarm_nodes.offline.shaper_modes import Mode

MODE = [Mode(4.0, 0.0)]


def test_undamped_zv_worst_case_is_its_closed_form():
    """Undamped ZV at frequency ratio r: V = |cos(π r / 2)| (100 %)."""
    cal = calibrate(MODE, band=0.2)
    score = {s.name: s for s in cal.scores}
    assert [s.name for s in cal.scores] == ['ZV', 'ZVD', 'EI', '2HUMP_EI']
    assert score['ZV'].worst_robust == pytest.approx(100 * abs(math.cos(math.pi * 1.1 / 2)),
                                                     rel=1e-9)
    assert score['ZVD'].worst_band == pytest.approx(100 * math.cos(math.pi * 0.8 / 2) ** 2,
                                                    rel=1e-9)
    assert score['EI'].worst_robust == pytest.approx(5.0, abs=1e-6)
    assert score['ZV'].added_s == pytest.approx(0.125)
    assert score['2HUMP_EI'].added_s == pytest.approx(0.375)


def test_the_recommendation_is_the_shortest_shaper_within_the_target():
    cal = calibrate(MODE)
    assert cal.recommended == 'ZVD'     # ZV leaves 15.6 % at ±10 %; ZVD 2.4 %, as short as EI
    assert calibrate(MODE, target=20.0).recommended == 'ZV'
    assert calibrate(MODE, robust_band=0.2, target=5.0).recommended == '2HUMP_EI'
    strict = calibrate(MODE, target=0.01)
    assert strict.recommended == 'ZVD' and strict.reason.startswith('no shaper stays')


def test_several_modes_take_the_worst_mode():
    modes = [Mode(4.0, 0.01), Mode(13.0, 0.02)]
    cal = calibrate(modes)
    s = cal.scores[0].shaper
    assert s.name == 'ZV*ZV'
    e = np.array([0.05])
    per_mode = [remaining_curve(s, [m], e)[0] for m in modes]
    assert remaining_curve(s, modes, e)[0] == max(per_mode)
    assert per_mode[0] != per_mode[1]


@pytest.mark.parametrize('kwargs, message', [
    ({'band': 0.0}, 'band 0.0 outside [0.01, 0.9]'),
    ({'band': 0.1, 'robust_band': 0.2}, 'robust band 0.2 outside (0, 0.1]'),
])
def test_bad_bands_are_rejected(kwargs, message):
    with pytest.raises(ShaperError) as err:
        calibrate(MODE, **kwargs)
    assert message in str(err.value)
    with pytest.raises(ShaperError, match='no mode'):
        calibrate([])
