"""CGL nodes, differentiation matrix and barycentric interpolation against closed forms."""
from __future__ import annotations

import numpy as np
import pytest

from flexarm_nodes.planning.chebyshev import (
    barycentric,
    cgl_nodes,
    cgl_times,
    cgl_weights,
    differentiation_matrix,
    interpolate_in_time,
)


def test_the_nodes_are_the_extrema_of_the_chebyshev_polynomial():
    s = cgl_nodes(12)
    assert s[0] == -1.0 and s[-1] == 1.0 and np.all(np.diff(s) > 0)
    # T_N(s) = cos(N arccos s) is ±1 at the CGL nodes
    np.testing.assert_allclose(np.abs(np.cos(12 * np.arccos(s))), 1.0, atol=1e-12)
    np.testing.assert_allclose(cgl_times(12, 4.0)[[0, 6, 12]], [0.0, 2.0, 4.0])


def test_the_closed_form_weights_equal_the_general_barycentric_weights():
    s = cgl_nodes(9)
    general = np.array([1.0 / np.prod(s[j] - np.delete(s, j)) for j in range(s.size)])
    w = cgl_weights(9)
    np.testing.assert_allclose(general / general[0], w / w[0], rtol=1e-10)


@pytest.mark.parametrize('n', [4, 12, 20])
def test_the_differentiation_matrix_differentiates_polynomials_exactly(n):
    s = cgl_nodes(n)
    rng = np.random.default_rng(n)
    c = rng.normal(size=n + 1)                       # a polynomial of degree n
    p = np.polynomial.Polynomial(c)
    np.testing.assert_allclose(differentiation_matrix(n) @ p(s), p.deriv()(s), atol=1e-9)


def test_the_differentiation_matrix_of_a_sine_converges_spectrally():
    s = cgl_nodes(16)
    np.testing.assert_allclose(differentiation_matrix(16) @ np.sin(2 * s), 2 * np.cos(2 * s),
                               atol=1e-9)


def test_barycentric_interpolation_reproduces_a_polynomial_between_the_nodes():
    n = 12
    p = np.polynomial.Polynomial(np.arange(1.0, n + 2.0) / 10.0)
    s = np.linspace(-1, 1, 101)
    out = barycentric(cgl_nodes(n), cgl_weights(n), p(cgl_nodes(n)), s)
    np.testing.assert_allclose(out, p(s), atol=1e-10)


def test_barycentric_interpolation_is_exact_at_the_nodes_and_works_in_time():
    vals = np.column_stack([np.arange(13.0), -np.arange(13.0)])
    t = cgl_times(12, 3.0)
    np.testing.assert_allclose(interpolate_in_time(vals, 3.0, t), vals, atol=1e-9)
    # Runge's function: the CGL interpolant converges (no equispaced blow-up)
    s = np.linspace(-1, 1, 401)
    f = 1.0 / (1.0 + 25.0 * s ** 2)
    err = np.max(np.abs(barycentric(cgl_nodes(64), cgl_weights(64),
                                    1.0 / (1.0 + 25.0 * cgl_nodes(64) ** 2), s) - f))
    assert err < 1e-5


def test_bad_node_counts_are_refused_with_the_range():
    with pytest.raises(ValueError, match=r'N = 1: expected an integer .* \[2, 200\]'):
        cgl_nodes(1)
