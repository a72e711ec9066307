"""The aware-payoff study (flexarm_studies/aware_payoff.py) on a tiny grid: the real tudora3
plant, cascade and MPC in one process, short runs."""
from __future__ import annotations

import math

import numpy as np
import pytest

from flexarm_studies import aware_payoff as ap


def test_the_hit_adds_the_asked_plane1_strain_at_the_start_pose():
    plant = ap.tudora3_with_payload(0.3)
    q0, _ = ap.experiment3(math.pi / 2)
    plant.reset(q0)
    rest = np.array(plant.strain())
    plant.set_elastic_state(ap.plane1_hit(plant, q0, 50.0))
    hit = np.array(plant.strain()) - rest
    assert hit[0] == pytest.approx(50.0, rel=0.05) and abs(hit[1]) < 1.0


def test_a_heavier_payload_lowers_the_first_mode():
    q0, _ = ap.experiment3(0.0)
    f = [ap.tudora3_with_payload(m).natural_frequencies(q0)[0] for m in (0.0, 1.0)]
    assert f[1] < f[0]


def test_a_negative_payload_is_refused_with_its_value():
    with pytest.raises(ValueError, match='payload = -1.0 kg'):
        ap.tudora3_with_payload(-1.0)


def test_a_tiny_grid_returns_finite_rows_conventional_first():
    cases = ap.grid([math.pi / 2], [0.3], ['scheduled'], [ap.Planner('geometric', 1.5)])
    seen = []
    rows = ap.run_study(cases, duration=3.0, progress=lambda i, note: seen.append(i))
    assert seen == [1, 2]
    assert [r.case.planner.beta for r in rows] == [0.0, 1.5]
    for r in rows:
        assert math.isfinite(r.decay_s) and 0 < r.decay_s < 3.0
        assert all(math.isfinite(x) and x > 0 for x in (r.hit_peak, r.vibration_rms,
                                                         r.motion_rms))
        assert r.hit_peak == pytest.approx(50.0, rel=0.6)
    # the aware planner lifts the shoulder off q2 = −π/2, the conventional one does not
    assert rows[0].q2_max < -1.5 < rows[1].q2_max


def test_ratio_of_two_never_settled_cases_is_one_and_undefined_is_nan():
    assert ap.ratio(math.inf, math.inf) == 1.0
    assert math.isnan(ap.ratio(1.0, 0.0))
    assert ap.ratio(1.0, 2.0) == 0.5
