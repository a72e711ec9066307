"""The whole tudora3 arm vs the continuum closed form (cantilever + rigid downstream body)."""
from __future__ import annotations

import numpy as np
import pytest

from flexarm_nodes.models import beam
from flexarm_nodes.models.finite_segment_reference import (
    tip_body_eigenvalues,
    tip_body_frequencies,
)

from .finite_segment_robots import plant_from, tudora3_dict


@pytest.mark.parametrize('mu, j', [(0.0, 0.0), (0.5, 0.1), (3.0, 0.02)])
def test_reduces_to_the_centred_tip_mass_equation(mu, j):
    np.testing.assert_allclose(tip_body_eigenvalues(3, mu, 0.0, j), beam.eigenvalues(3, mu, j),
                               rtol=1e-10)


def test_offset_tip_body_lowers_the_first_mode():
    """Moving a point mass 0.1 m beyond the tip (s = m d, J = m d²) lowers mode 1."""
    f0 = tip_body_frequencies(1, 0.5, 10.0, 0.3, 0.3, 0.0, 0.0)[0]
    f1 = tip_body_frequencies(1, 0.5, 10.0, 0.3, 0.3, 0.3 * 0.1, 0.3 * 0.1 ** 2)[0]
    assert f1 < f0


def _arm(segments: int):
    d = tudora3_dict()
    d['gravity'] = [0.0, 0.0, 0.0]
    for j in d['joints']:
        if j['link']['type'] == 'elastic':
            j['link']['elastic']['segments'] = segments
    return plant_from(d)


def test_tudora3_converges_to_the_continuum_arm():
    ref = _arm(5).closed_form_frequencies(2)
    errs = {}
    for n in (5, 20):
        f = _arm(n).natural_frequencies(np.zeros(3))[:2]
        errs[n] = np.abs(f - ref) / ref
        print(f'n = {n:2d}: modes {np.round(f, 5)} Hz vs continuum {np.round(ref, 5)} Hz, '
              f'errors {np.round(100 * errs[n], 4)} %')
    assert np.all(errs[5] < 0.01)
    assert np.all(errs[20] < 0.001)
    assert np.all(errs[5] / errs[20] > 10)        # ≈ 16 for O(1/n²)
