"""perturbed_piezo_link: the rig of a model-error study — its first clamped frequency and
modal damping are the scaled closed forms, and with unit scales it is the robot file's plant."""
from __future__ import annotations

import math

import numpy as np
import pytest

from flexarm_nodes.models.registry import build_plant
from flexarm_nodes.offline.batch_sim import LoopSpec, PiezoLinkBatch
from flexarm_nodes.offline.knot_move import KnotBasis, KnotMove
from flexarm_nodes.offline.perturbed_plant import (
    PlantErrorSpecError,
    clamped_modes,
    perturbed_piezo_link,
)
from flexarm_nodes.offline.prescribed_hub import PrescribedHubBatch

ZETA = 0.023     # config/robots/piezo_link.yaml link.damping_ratio


@pytest.fixture(scope='module')
def nominal():
    return build_plant('piezo_link')


def mode_eigenvalue(plant, k: int) -> complex:
    """The upper eigenvalue of clamped mode k (mass-normalised: η̈ + d η̇ + ω² η = 0)."""
    d, w2 = plant.D[k + 1, k + 1], plant.K[k + 1, k + 1]
    lam = np.linalg.eigvals(np.array([[0.0, 1.0], [-w2, -d]]))
    return complex(lam[np.argmax(lam.imag)])


def test_first_frequency_is_five_percent_up_and_every_damping_ratio_half_as_much_again(nominal):
    rig = perturbed_piezo_link(1.05, 1.5)
    w0 = math.sqrt(nominal.K[1, 1])
    lam = mode_eigenvalue(rig, 0)
    # λ = −ζω ± iω√(1 − ζ²): |λ| = ω, −Re λ / |λ| = ζ
    assert abs(lam) == pytest.approx(1.05 * w0, rel=1e-12)
    assert -lam.real / abs(lam) == pytest.approx(1.5 * ZETA, rel=1e-12)
    f_nom, z_nom = clamped_modes(nominal)
    f_rig, z_rig = clamped_modes(rig)
    assert f_rig[0] == pytest.approx(1.05 * f_nom[0], rel=1e-12)
    np.testing.assert_allclose(f_rig[1:], f_nom[1:], rtol=1e-12)
    np.testing.assert_allclose(z_nom, ZETA, rtol=1e-12)
    np.testing.assert_allclose(z_rig, 1.5 * ZETA, rtol=1e-12)
    for name in ('M', 'B', 'C_strain'):           # mode shapes and coupling untouched
        np.testing.assert_array_equal(getattr(rig, name), getattr(nominal, name))


def test_unit_scales_give_the_nominal_batch_sample_for_sample(nominal):
    same = perturbed_piezo_link(1.0, 1.0)
    for name in ('M', 'D', 'K', 'B', 'C_strain'):
        np.testing.assert_array_equal(getattr(same, name), getattr(nominal, name))
    t = np.arange(1000) * 0.002
    q, v, _ = KnotBasis(KnotMove(), t).evaluate(np.linspace(-0.05, 0.05, 20).reshape(2, 10))
    for make, spec in ((PiezoLinkBatch, LoopSpec(pzt=True)),
                       (PrescribedHubBatch, LoopSpec(ideal_hub=True, pzt=True))):
        a, b = make(nominal, spec).simulate(q, v), make(same, spec).simulate(q, v)
        for field in ('energy', 'strain', 'torque', 'voltage'):
            np.testing.assert_array_equal(getattr(a, field), getattr(b, field))


def test_the_frequency_scale_applies_on_top_of_a_payload():
    loaded = clamped_modes(perturbed_piezo_link(payload=0.05))[0]
    both = clamped_modes(perturbed_piezo_link(1.05, payload=0.05))[0]
    assert loaded[0] < 3.0                       # 50 g at the tip of a 105 g strip
    assert both[0] == pytest.approx(1.05 * loaded[0], rel=1e-12)
    np.testing.assert_allclose(both[1:], loaded[1:], rtol=1e-12)


@pytest.mark.parametrize('kwargs, message', [
    ({'freq_scale': 3.0}, 'freq_scale = 3.0: expected a value in [0.5, 2]'),
    ({'damping_scale': -1.0}, 'damping_scale = -1.0: expected a value in [0, 100]'),
    ({'damping_scale': 50.0}, '0.023 x 50 = 1.15 must stay < 1'),
    ({'payload': float('nan')}, 'payload = nan: expected a value in [0, 10] kg'),
    ({'robot': 'tudora3'}, "expected an assumed_modes robot"),
])
def test_bad_settings_are_rejected_naming_the_value(kwargs, message):
    with pytest.raises(PlantErrorSpecError) as err:
        perturbed_piezo_link(**kwargs)
    assert message in str(err.value)
