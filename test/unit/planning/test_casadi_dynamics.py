"""The casadi RNEA and forward kinematics against pinocchio on ind6."""
from __future__ import annotations

import casadi as ca
import numpy as np
import pinocchio as pin
import pytest

from flexarm_nodes.models.registry import build_plant
from flexarm_nodes.planning.casadi_dynamics import (
    NumericDynamics,
    RigidDynamics,
    frame_placement,
    rnea,
)


@pytest.fixture(scope='module')
def ind6():
    return build_plant('ind6')


def test_the_casadi_rnea_equals_pinocchios(ind6):
    m = ind6.model
    q, qd, qdd = (ca.SX.sym(k, 6) for k in ('q', 'qd', 'qdd'))
    f = ca.Function('f', [q, qd, qdd], [rnea(m, q, qd, qdd)])
    d = m.createData()
    rng = np.random.default_rng(3)
    for _ in range(5):
        a, b, c = rng.normal(size=(3, 6))
        np.testing.assert_allclose(np.asarray(f(a, b, c)).ravel(), pin.rnea(m, d, a, b, c),
                                   atol=1e-9)


def test_the_armature_adds_the_rotor_torque(ind6):
    src = RigidDynamics(ind6.model, ind6.dyn.B)
    q, qd, qdd = (ca.SX.sym(k, 6) for k in ('q', 'qd', 'qdd'))
    f = ca.Function('f', [q, qd, qdd], [src.symbolic(q, qd, qdd)])
    a = np.full(6, 0.3)
    d = ind6.model.createData()
    np.testing.assert_allclose(np.asarray(f(a, a, a)).ravel(),
                               pin.rnea(ind6.model, d, a, a, a) + ind6.dyn.B * a, atol=1e-9)


def test_the_casadi_frame_placement_equals_pinocchios(ind6):
    m = ind6.model
    q = ca.SX.sym('q', 6)
    R, p = frame_placement(m, 'flange_tip', q)
    f = ca.Function('f', [q], [R, p])
    d = m.createData()
    qv = np.random.default_rng(4).normal(size=6)
    pin.framesForwardKinematics(m, d, qv)
    M = d.oMf[m.getFrameId('flange_tip')]
    Rv, pv = f(qv)
    np.testing.assert_allclose(np.asarray(Rv), M.rotation, atol=1e-12)
    np.testing.assert_allclose(np.asarray(pv).ravel(), M.translation, atol=1e-12)


def test_a_numeric_model_is_pluggable_with_finite_difference_derivatives(ind6):
    m = ind6.model
    d = m.createData()
    src = NumericDynamics(lambda q, qd, qdd: pin.rnea(m, d, q, qd, qdd), 6)
    q, qd, qdd = (ca.MX.sym(k, 6) for k in ('q', 'qd', 'qdd'))
    tau = src.symbolic(q, qd, qdd)
    J = ca.Function('J', [q, qd, qdd], [ca.jacobian(tau, qdd)])
    a = np.full(6, 0.2)
    np.testing.assert_allclose(np.asarray(J(a, a, a)), ind6.dyn.mass_matrix(a), atol=1e-4)
