"""SensorBank: the small-bank (Python float) and numpy paths equal the defining formula
measured = clip(quantise(gain · true + offset + noise), ±saturation), noise from the seeded
generator drawn in the order of the calls."""
import numpy as np
import pytest

import flexarm_nodes.models.sensors as sensors
from flexarm_nodes.models.sensors import ChannelSpec, SensorBank

CHANNELS = (ChannelSpec('a', 2.0, 0.5, 0.3, 0.1, 3.0), ChannelSpec('b'),
            ChannelSpec('c', 1.0, 0.0, 0.2, 0.0, 1.0), ChannelSpec('d', -1.0, 1.0, 0.0, 0.5))


def reference(true_rows, seed, chans):
    rng = np.random.default_rng(seed)
    g = np.array([c.gain for c in chans])
    o = np.array([c.offset for c in chans])
    s = np.array([c.noise_std for c in chans])
    q = np.array([c.quantization for c in chans])
    sat = np.array([c.saturation for c in chans])
    out = []
    for x in true_rows:
        y = g * x + o + s * rng.standard_normal(len(chans))
        y = np.where(q > 0, np.round(y / np.where(q > 0, q, 1)) * np.where(q > 0, q, 1), y)
        out.append(np.clip(y, -sat, sat))
    return np.array(out)


@pytest.mark.parametrize('small', [4, 0])
@pytest.mark.parametrize('n', [1, 4])
def test_paths_match_the_formula(monkeypatch, small, n):
    monkeypatch.setattr(sensors, 'SMALL_BANK', small)
    chans = CHANNELS[:n]
    xs = np.random.default_rng(9).normal(size=(600, n)) * 4  # > one noise block
    bank = SensorBank(chans, np.random.default_rng(7))
    got = np.array([bank.measure(x) for x in xs])
    np.testing.assert_allclose(got, reference(xs, 7, chans), rtol=0, atol=1e-12)
