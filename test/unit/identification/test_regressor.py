"""regressor.py: Y δ against pinocchio's RNEA, eq. 3 columns, base parameters."""
from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from flexarm_nodes.identification.errors import IdentificationError
from flexarm_nodes.identification.regressor import RigidRegressor, random_states

from .conftest import rigid_torque


def test_regressor_times_true_parameters_is_the_rigid_rnea(reg, truth, ind6):
    rng = np.random.default_rng(1)
    Q, QD, QDD = random_states(6, 40, rng, ind6.position_limits)
    rigid = RigidRegressor(truth.model, truth.thresholds, friction=False)
    data = truth.model.createData()
    for k in range(40):
        rnea = pin.rnea(truth.model, data, Q[k], QD[k], QDD[k])
        Y = rigid.rows(Q[k], QD[k], QDD[k])
        assert np.max(np.abs(Y @ truth.parameters(False) - rnea - truth.rotor * QDD[k])) \
            < 1e-9
        assert np.max(np.abs(Y[:, :60] @ truth.parameters(False)[:60] - rnea)) < 1e-9


def test_friction_columns_give_the_plants_eq3_friction_in_every_regime(reg, truth):
    # sticking zone, regime 1, regime 2 and both signs
    for w in (0.005, -0.015, 0.3, -0.5, 0.9, -2.0):
        qd = np.full(6, w)
        F = reg.friction_columns(qd)
        phi = truth.parameters(True)[66:]
        assert np.max(np.abs(F @ phi - truth.friction.torque(qd))) < 1e-12


def test_base_parameters_reproduce_the_torques(reg, base, truth, ind6):
    rng = np.random.default_rng(2)
    Q, QD, QDD = random_states(6, 60, rng, ind6.position_limits)
    W = reg.stack(Q, QD, QDD)
    tau = rigid_torque(truth, Q, QD, QDD).ravel()
    beta = base.of(truth.parameters(True))
    assert base.rank < reg.n_params
    assert np.max(np.abs(base.regressor(W) @ beta - tau)) < 1e-9
    # and W δ = W_b K δ for any δ, not only the true one
    d = rng.normal(size=reg.n_params)
    assert np.max(np.abs(W @ d - base.regressor(W) @ base.of(d))) < 1e-8


def test_the_base_regressor_has_full_column_rank(reg, base, ind6):
    rng = np.random.default_rng(3)
    Wb = base.regressor(reg.stack(*random_states(6, 200, rng, ind6.position_limits)))
    assert np.linalg.matrix_rank(Wb) == base.rank


def test_stack_refuses_mismatched_shapes(reg):
    with pytest.raises(IdentificationError, match=r'expected three \(N, 6\) arrays'):
        reg.stack(np.zeros((3, 6)), np.zeros((3, 6)), np.zeros((3, 5)))
