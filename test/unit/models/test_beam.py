"""Cantilever closed forms (flexarm_nodes.models.beam) against a fine finite-element model."""
import numpy as np
import pytest
import scipy.linalg

from flexarm_nodes.models import beam, fem

L, EI, RHOA = 0.65, 1.4, 0.162


def fem_clamped_frequencies(n, tip_mass=0.0, tip_inertia=0.0, ne=60):
    m = fem.mesh([fem.Section(ne, L, EI, RHOA)])
    M, K = fem.assemble(m, tip_mass=tip_mass, tip_inertia=tip_inertia)
    w2 = scipy.linalg.eigh(K[1:, 1:], M[1:, 1:], eigvals_only=True)
    return np.sqrt(w2[:n]) / (2 * np.pi)


def test_bare_cantilever_roots_match_textbook():
    lam = beam.eigenvalues(4)
    np.testing.assert_allclose(lam, [1.8751041, 4.6940911, 7.8547574, 10.9955407], rtol=1e-7)


@pytest.mark.parametrize('tip_mass,tip_inertia', [(0.0, 0.0), (0.05, 0.0), (0.1, 2e-4),
                                                  (0.0, 5e-4), (0.3, 1e-3)])
def test_characteristic_equation_signs_match_fine_fem(tip_mass, tip_inertia):
    closed = beam.natural_frequencies(4, L, EI, RHOA, tip_mass, tip_inertia)
    fine = fem_clamped_frequencies(4, tip_mass, tip_inertia)
    np.testing.assert_allclose(closed, fine, rtol=2e-5)


def test_static_tip_deflection_formula_matches_fem():
    m = fem.mesh([fem.Section(10, L, EI, RHOA)])
    _, K = fem.assemble(m)
    f = np.zeros(m.n_dof)
    f[-2] = 1.5
    q = np.linalg.solve(K[1:, 1:], f)
    assert q[-2] == pytest.approx(beam.static_tip_deflection(1.5, L, EI), rel=1e-10)


def test_mode_shapes_are_orthonormal_and_stable_for_high_modes():
    lam = beam.eigenvalues(30)
    xg, wg = np.polynomial.legendre.leggauss(400)
    x = 0.5 * L * (xg + 1)
    w = 0.5 * L * wg
    phi = np.array([beam.mode_shape(x, L, lk) for lk in lam])
    dd = np.array([beam.mode_shape(x, L, lk, 2) for lk in lam])
    gram = (phi * w) @ phi.T / L
    np.testing.assert_allclose(gram, np.eye(30), atol=1e-9)
    stiff = (dd * w) @ dd.T / L
    np.testing.assert_allclose(stiff, np.diag((lam / L) ** 4), rtol=1e-7,
                               atol=1e-9 * (lam[-1] / L) ** 4)
    tip = np.array([beam.mode_shape(L, L, lk) for lk in lam])
    np.testing.assert_allclose(np.abs(tip), 2.0, rtol=1e-9)
    for lk in lam:                       # free end: no moment, no shear
        assert abs(beam.mode_shape(L, L, lk, 2)) < 1e-8 * (lk / L) ** 2
        assert abs(beam.mode_shape(L, L, lk, 3)) < 1e-8 * (lk / L) ** 3
        assert beam.mode_shape(0.0, L, lk, 2) > 0


def test_mode_shape_with_tip_mass_satisfies_shear_condition():
    mu = 0.5
    lam = beam.eigenvalues(3, mu=mu)
    for lk in lam:
        beta = lk / L
        # EI w'''(L) = -M w^2 w(L)  ->  w'''/beta^3 = -mu*lam * w
        lhs = beam.mode_shape(L, L, lk, 3, mu) / beta**3
        rhs = -mu * lk * beam.mode_shape(L, L, lk, 0, mu)
        assert lhs == pytest.approx(rhs, rel=1e-8, abs=1e-10)
        assert abs(beam.mode_shape(L, L, lk, 2, mu)) < 1e-8 * beta**2


def test_derivatives_are_consistent():
    lk = beam.eigenvalues(3)[2]
    x = np.linspace(0.05, 0.6, 7)
    h = 1e-6
    for d in range(3):
        num = (beam.mode_shape(x + h, L, lk, d) - beam.mode_shape(x - h, L, lk, d)) / (2 * h)
        np.testing.assert_allclose(num, beam.mode_shape(x, L, lk, d + 1), rtol=1e-5, atol=1e-5)


def test_stepped_closed_form_reduces_to_uniform_and_matches_stepped_fem():
    split = [(0.2, EI, RHOA), (0.45, EI, RHOA)]
    np.testing.assert_allclose(beam.stepped_natural_frequencies(3, split, 0.1, 2e-4),
                               beam.natural_frequencies(3, L, EI, RHOA, 0.1, 2e-4), rtol=1e-9)
    segs = [(0.05, 4 * EI, 2 * RHOA), (0.1, 2 * EI, 1.5 * RHOA), (0.5, EI, RHOA)]
    m = fem.mesh([fem.Section(20, 0.05, 4 * EI, 2 * RHOA), fem.Section(20, 0.1, 2 * EI, 1.5 * RHOA),
                  fem.Section(80, 0.5, EI, RHOA)])
    M, K = fem.assemble(m, tip_mass=0.03, tip_inertia=1e-4)
    fine = np.sqrt(scipy.linalg.eigh(K[1:, 1:], M[1:, 1:], eigvals_only=True)[:3]) / (2 * np.pi)
    np.testing.assert_allclose(beam.stepped_natural_frequencies(3, segs, 0.03, 1e-4), fine,
                               rtol=1e-5)
