"""Shared, built-once pieces of ind6 for the identification tests."""
from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from flexarm_nodes.identification.regressor import RigidRegressor, base_parameters
from flexarm_nodes.identification.robot_model import robot_truth
from flexarm_nodes.models.registry import build_plant


@pytest.fixture(scope='session')
def ind6():
    return build_plant('ind6')


@pytest.fixture(scope='session')
def truth(ind6):
    return robot_truth(ind6)


@pytest.fixture(scope='session')
def reg(truth):
    return RigidRegressor(truth.model, truth.thresholds)


@pytest.fixture(scope='session')
def base(reg, ind6):
    return base_parameters(reg, ind6.position_limits)


def rigid_torque(truth, Q, QD, QDD, friction=None) -> np.ndarray:
    """τ = RNEA + B q̈ + f(q̇) of the robot file per sample, (N, n); `friction` (an object
    with torque(w)) replaces the robot file's."""
    data = truth.model.createData()
    f = truth.friction if friction is None else friction
    return np.array([pin.rnea(truth.model, data, Q[k], QD[k], QDD[k]) + truth.rotor * QDD[k]
                     + f.torque(QD[k]) for k in range(Q.shape[0])])
