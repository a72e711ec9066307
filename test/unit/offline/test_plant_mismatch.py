"""The mismatched plant of a model-error study, against closed forms: the frequency factor
scales every clamped frequency, the damping factor every modal damping ratio, the payload
adds m r rᵀ; the nominal plant is untouched."""
from __future__ import annotations

import numpy as np
import pytest

from flexarm_nodes.models.registry import build_plant
from flexarm_nodes.offline.batch_sim import BatchSpecError, LoopSpec, PiezoLinkBatch
from flexarm_nodes.offline.plant_mismatch import (
    MismatchError,
    PlantMismatch,
    mismatched_plant,
    tip_vector,
)


@pytest.fixture(scope='module')
def piezo():
    return build_plant('piezo_link')


def _damping_ratios(plant):
    """ζ_i = d_i / (2 ω_i) of the clamped modes (M_ηη = I, diagonal D_ηη and K_ηη)."""
    k, d = np.diag(plant.K)[1:], np.diag(plant.D)[1:]
    return d / (2 * np.sqrt(k))


def test_no_mismatch_is_the_nominal_plant(piezo):
    same = mismatched_plant(piezo, PlantMismatch())
    for a in ('M', 'D', 'K', 'B', 'C_strain'):
        assert np.array_equal(getattr(same, a), getattr(piezo, a))
    assert same is not piezo


def test_frequency_factor_scales_every_clamped_frequency(piezo):
    f0 = piezo.natural_frequencies()
    bent = mismatched_plant(piezo, PlantMismatch(frequency_factor=0.9))
    np.testing.assert_allclose(bent.natural_frequencies(), 0.9 * f0, rtol=1e-12)
    np.testing.assert_allclose(_damping_ratios(bent), _damping_ratios(piezo), rtol=1e-12)
    np.testing.assert_array_equal(piezo.natural_frequencies(), f0)     # nominal untouched


def test_damping_factor_scales_every_damping_ratio(piezo):
    soft = mismatched_plant(piezo, PlantMismatch(damping_factor=2.0))
    np.testing.assert_allclose(_damping_ratios(soft), 2.0 * np.full(3, 0.023), rtol=1e-12)
    np.testing.assert_array_equal(soft.natural_frequencies(), piezo.natural_frequencies())


def test_payload_adds_a_tip_point_mass(piezo):
    m = 0.01
    heavy = mismatched_plant(piezo, PlantMismatch(payload=m))
    r = tip_vector(piezo)
    assert r[0] == pytest.approx(0.65)                       # hub column: the tip radius
    np.testing.assert_allclose(heavy.M - piezo.M, m * np.outer(r, r), rtol=0, atol=1e-15)
    assert heavy.M[0, 0] == pytest.approx(piezo.M[0, 0] + m * 0.65**2)
    assert heavy.natural_frequencies()[0] < piezo.natural_frequencies()[0]


@pytest.mark.parametrize('kw, message', [
    ({'frequency_factor': 0.0}, 'frequency_factor = 0.0: expected a value in [0.1, 10]'),
    ({'damping_factor': -1}, 'damping_factor = -1: expected a value in [0, 100]'),
    ({'payload': float('nan')}, 'payload = nan: expected a value in [0, 100]'),
])
def test_out_of_range_mismatch_is_refused(kw, message):
    with pytest.raises(MismatchError) as err:
        PlantMismatch(**kw)
    assert str(err.value) == message


def test_only_lti_single_link_plants(piezo):
    with pytest.raises(MismatchError, match='expected an LtiSingleLinkPlant'):
        mismatched_plant(object(), PlantMismatch())


def test_batch_gains_default_to_the_plants_inertia(piezo):
    loop = LoopSpec()
    own = PiezoLinkBatch(piezo, loop)
    same = PiezoLinkBatch(piezo, loop, gain_inertia=float(piezo.M[0, 0]))
    assert (own.kp, own.ki) == (same.kp, same.ki)
    double = PiezoLinkBatch(piezo, loop, gain_inertia=2 * float(piezo.M[0, 0]))
    assert double.kp == pytest.approx(2 * own.kp) and double.ki == pytest.approx(2 * own.ki)
    with pytest.raises(BatchSpecError, match='gain_inertia = 0.0: expected a finite value > 0'):
        PiezoLinkBatch(piezo, loop, gain_inertia=0.0)
