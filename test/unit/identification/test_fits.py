"""ols.py, consistent.py, physical.py on rigid-model data: exact recovery, the LMIs, and
what noise plus a friction the model cannot represent does to plain least squares."""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from flexarm_nodes.identification.consistent import (
    ConsistentSettings,
    consistent_least_squares,
    feasibility,
)
from flexarm_nodes.identification.errors import IdentificationError
from flexarm_nodes.identification.excitation import ExcitationSettings, design_excitation, limit_box
from flexarm_nodes.identification.ols import ordinary_least_squares
from flexarm_nodes.identification.physical import pseudo_inertia, violations
from flexarm_nodes.identification.regressor import random_states

from .conftest import rigid_torque

#: consistent fit on noise-free data: relative base-parameter error (|β| floored at 1 % of
#: the largest) — the solver's tolerance, not a modelling error
CONSISTENT_TOL = 1e-4


def _relative(beta_hat, beta):
    return np.abs(beta_hat - beta) / np.maximum(np.abs(beta), 1e-2 * np.max(np.abs(beta)))


@pytest.fixture(scope='module')
def clean(reg, base, truth, ind6):
    rng = np.random.default_rng(4)
    Q, QD, QDD = random_states(6, 300, rng, ind6.position_limits)
    Wb = base.regressor(reg.stack(Q, QD, QDD))
    return Wb, rigid_torque(truth, Q, QD, QDD).ravel()


def test_ols_recovers_the_base_parameters_exactly_without_noise(clean, base, truth):
    Wb, tau = clean
    fit = ordinary_least_squares(Wb, tau)
    beta = base.of(truth.parameters(True))
    assert np.max(_relative(fit.beta, beta)) < 1e-9
    assert fit.residual_rms < 1e-9


def test_consistent_fit_satisfies_the_lmis_and_recovers_the_parameters(clean, base, truth,
                                                                       reg):
    Wb, tau = clean
    res = consistent_least_squares(Wb, tau, base, 6)
    assert res.ok
    for k in range(6):
        J = pseudo_inertia(res.delta[10 * k:10 * k + 10])
        assert np.linalg.eigvalsh(J)[0] >= -1e-8
        assert res.delta[10 * k] >= ConsistentSettings().min_mass - 1e-8
    assert np.min(res.delta[60:]) >= -1e-8
    assert violations(res.delta, reg.names, 6, 1e-8) == []
    assert np.max(_relative(res.beta, base.of(truth.parameters(True)))) < CONSISTENT_TOL


def test_the_true_parameters_are_physical_and_a_negative_mass_is_not(truth, reg):
    d = truth.parameters(True)
    assert violations(d, reg.names, 6) == []
    bad = d.copy()
    bad[30] = -1.0                                  # joint4's mass
    what = [v.what for v in violations(bad, reg.names, 6)]
    assert 'joint4: mass' in what and 'joint4: pseudo-inertia λ_min' in what


def test_noise_and_a_friction_mismatch_make_ols_impossible_but_not_the_consistent_fit(
        reg, base, truth, ind6):
    class Mismatch:  # 15 % stronger forward than backward; regime 2 from 1.5 ω_l
        def __init__(self, f):
            self.f = replace(f, regime2_speed=f.regime2_speed * 1.5)

        def torque(self, w):
            return self.f.torque(w) * np.where(w >= 0, 1.15, 0.85)

    start = np.asarray(ind6.spec.poses['p1'])
    box = limit_box(start, ind6.position_limits, ind6.planner_velocity_limits,
                    ind6.planner_acceleration_limits, 1.0)
    traj = design_excitation(reg, base, start, box, ExcitationSettings(iterations=0)).trajectory
    t = np.arange(0.0, 12.0, 0.01)
    Q, QD, QDD = traj.evaluate(t)
    rng = np.random.default_rng(0)
    tau = rigid_torque(truth, Q, QD, QDD, Mismatch(truth.friction))
    tau += rng.normal(size=tau.shape) * 0.01 * ind6.torque_limits
    Wb = base.regressor(reg.stack(Q, QD, QDD))
    ols = ordinary_least_squares(Wb, tau.ravel())
    check = feasibility(ols.beta, base, 6)
    assert check.worst > 1e-6
    assert violations(check.delta, reg.names, 6, 1e-6)
    res = consistent_least_squares(Wb, tau.ravel(), base, 6)
    assert res.ok and violations(res.delta, reg.names, 6, 1e-6) == []


def test_least_squares_refuses_bad_shapes_and_nan():
    with pytest.raises(IdentificationError, match='one torque per row'):
        ordinary_least_squares(np.zeros((10, 3)), np.zeros(9))
    with pytest.raises(IdentificationError, match='at least as many rows'):
        ordinary_least_squares(np.zeros((2, 3)), np.zeros(2))
    with pytest.raises(IdentificationError, match='non-finite'):
        ordinary_least_squares(np.full((4, 2), np.nan), np.zeros(4))


def test_consistent_settings_are_validated():
    with pytest.raises(IdentificationError, match=r'solver = .MOSEK.: expected CLARABEL or SCS'):
        ConsistentSettings(solver='MOSEK')
    with pytest.raises(IdentificationError, match=r'min_mass = -1: expected'):
        ConsistentSettings(min_mass=-1)
