"""PrescribedHubBatch: the link under a hub that follows its reference exactly ([OptPZT] §4)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from flexarm_nodes.models.registry import build_plant
from flexarm_nodes.offline.batch_sim import BatchSpecError, LoopSpec, PiezoLinkBatch
from flexarm_nodes.offline.knot_move import KnotBasis, KnotMove
from flexarm_nodes.offline.prescribed_hub import PrescribedHubBatch, batch_for

DT = 0.002


@pytest.fixture(scope='module')
def plant():
    return build_plant('piezo_link')


def test_constant_hub_acceleration_gives_the_closed_form_step_response(plant):
    """q̈ = a₀ from rest: each mode η_k = −(m_k a₀/ω²)(1 − e^{−ζωt}(cos ω_d t +
    ζ/√(1−ζ²) sin ω_d t)), exactly at the samples (the mean acceleration per sample is a₀)."""
    a0 = 2.0
    t = np.arange(800) * DT
    r = PrescribedHubBatch(plant, LoopSpec(ideal_hub=True)).simulate(
        0.5 * a0 * t[None] ** 2, a0 * t[None] + 0.0 * t[None])
    eta = np.zeros((3, t.size))
    for k in range(3):
        w, z, m = math.sqrt(plant.K[k + 1, k + 1]), 0.023, plant.M[k + 1, 0]
        wd = w * math.sqrt(1 - z * z)
        eta[k] = -(m * a0 / w**2) * (1 - np.exp(-z * w * t) * (
            np.cos(wd * t) + z / math.sqrt(1 - z * z) * np.sin(wd * t)))
    strain = plant.C_strain[0, 1:] @ eta
    np.testing.assert_allclose(r.strain[0, :-1], strain[:-1], atol=1e-9 * np.max(np.abs(strain)))
    np.testing.assert_array_equal(r.theta[0], 0.5 * a0 * t ** 2)


@pytest.mark.parametrize('pzt', [False, True])
def test_closed_form_tail_equals_the_long_simulation(plant, pzt):
    t = np.arange(int(12 / DT)) * DT
    q, v, _ = KnotBasis(KnotMove(), t).evaluate(np.zeros((1, 10)))
    b = PrescribedHubBatch(plant, LoopSpec(ideal_hub=True, pzt=pzt))
    n = 400
    long = b.simulate(q, v, record=False)
    short = b.simulate(q[:, :n], v[:, :n], record=False)
    assert not short.clipped_last[0]
    assert b.tail_energy(short.final)[0] == pytest.approx(
        long.energy[0, n:].sum() * DT, rel=1e-5)     # the 12 s run leaves < 1e-5 of it


def test_batch_for_picks_the_simulator_and_the_loop_refuses_an_ideal_hub(plant):
    assert isinstance(batch_for(plant, LoopSpec(ideal_hub=True)), PrescribedHubBatch)
    assert isinstance(batch_for(plant, LoopSpec()), PiezoLinkBatch)
    with pytest.raises(BatchSpecError, match='ideal_hub = True'):
        PiezoLinkBatch(plant, LoopSpec(ideal_hub=True))
    with pytest.raises(BatchSpecError, match='expected an LtiSingleLinkPlant'):
        PrescribedHubBatch(build_plant('tudora3'))
    with pytest.raises(BatchSpecError, match='same shape'):
        PrescribedHubBatch(plant).simulate(np.zeros((1, 5)), np.zeros((1, 4)))
