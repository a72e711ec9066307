"""The delay-free transform reproduces the delayed system exactly ([DelayKF] §2.4)."""
import numpy as np
import pytest

from flexarm_nodes.estimation.delay_free import DelayFreeTransform, InputHistory
from flexarm_nodes.estimation.modal import discretize, modal_model

from ...support.reference_plant import hub_beam_model


@pytest.mark.parametrize('h', [0, 1, 3, 6])
def test_delay_free_state_maps_back_to_the_delayed_state(h):
    dm = discretize(modal_model(hub_beam_model()), 0.002)
    G = dm.Gamma_u[:, 1:]
    T = DelayFreeTransform(dm.Phi, G, h)
    hist = InputHistory(h, 1)
    rng = np.random.default_rng(h)
    x = np.zeros(4)            # delayed system
    z = T.to_delay_free(x, hist.pending())
    f = np.array([0.02])
    for _ in range(400):
        u = rng.normal(size=1) * 30
        acting = hist.push(u) if h else u
        # the transformation holds at every step
        x = dm.Phi @ x + G @ acting + dm.Gamma_f @ f
        z = dm.Phi @ z + T.Gamma_bar @ u + dm.Gamma_f @ f
        assert T.from_delay_free(z, hist.pending()) == pytest.approx(x, rel=1e-9, abs=1e-15)


def test_history_returns_the_input_h_samples_late():
    hist = InputHistory(2, 1)
    out = [hist.push(np.array([float(k)]))[0] for k in range(1, 6)]
    assert out == [0.0, 0.0, 1.0, 2.0, 3.0]
