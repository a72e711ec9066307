"""The collocation NLP: a 1-DOF double integrator against its KKT solution, and the ind6
line: limits, end conditions, duration and path deviation."""
from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from flexarm_msgs_py.values import Trajectory
from flexarm_nodes.models.registry import build_plant
from flexarm_nodes.offline.cartesian_line import plan_line
from flexarm_nodes.offline.trajectory_file import controller_limits, validate
from flexarm_nodes.planning.casadi_dynamics import RigidDynamics
from flexarm_nodes.planning.chebyshev import differentiation_matrix
from flexarm_nodes.planning.collocation import (
    CollocationError,
    CollocationSettings,
    NodeLimits,
    optimise,
)


class DoubleIntegrator:
    """u = q̈: the dynamics of a unit mass."""

    name = 'double integrator'
    expandable = True

    def symbolic(self, q, qd, qdd):
        return qdd


def _one_joint_model() -> pin.Model:
    m = pin.Model()
    j = m.addJoint(0, pin.JointModelRZ(), pin.SE3.Identity(), 'j')
    m.appendBodyToJoint(j, pin.Inertia.FromSphere(1.0, 0.1), pin.SE3.Identity())
    m.addFrame(pin.Frame('tip', j, pin.SE3(np.eye(3), np.array([1.0, 0.0, 0.0])),
                         pin.FrameType.OP_FRAME))
    return m


def _kkt_optimum(n: int, tf: float) -> np.ndarray:
    """min Σ_{k=1..N} (u̇_k)², u = D²q, u̇ = D³q (D in time), q_0 = 0, q_N = 1 and q̇, q̈ zero
    at both ends: an equality-constrained QP solved from its KKT system."""
    D = differentiation_matrix(n) * 2.0 / tf
    D3 = (D @ D @ D)[1:]
    D1, D2 = D, D @ D
    e = np.eye(n + 1)
    A = np.vstack([e[0], e[n], D1[0], D1[n], D2[0], D2[n]])
    b = np.array([0.0, 1.0, 0, 0, 0, 0])
    H = 2 * D3.T @ D3
    K = np.block([[H, A.T], [A, np.zeros((6, 6))]])
    return np.linalg.lstsq(K, np.concatenate([np.zeros(n + 1), b]), rcond=None)[0][:n + 1]


def test_the_nlp_of_a_double_integrator_hits_its_known_optimum():
    n, tf = 8, 2.0
    t = np.linspace(0.0, tf, 201)
    s = t / tf
    q = 10 * s**3 - 15 * s**4 + 6 * s**5                # a quintic as the original
    qd = (30 * s**2 - 60 * s**3 + 30 * s**4) / tf
    orig = Trajectory(('j',), t, q[:, None], qd[:, None], np.zeros((t.size, 1)))
    wide = NodeLimits(np.array([[-10.0, 10.0]]), np.array([100.0]), np.array([100.0]))
    res = optimise(orig, DoubleIntegrator(), _one_joint_model(), wide,
                   CollocationSettings(n_intervals=n, path_tolerance=None, frame='tip',
                                       tol=1e-12))
    assert res.status == 'ok'
    np.testing.assert_allclose(res.q[:, 0], _kkt_optimum(n, tf), atol=1e-7)
    np.testing.assert_allclose(res.u[:, 0], res.qdd[:, 0], atol=1e-8)


@pytest.fixture(scope='module')
def line_result():
    p = build_plant('ind6')
    line = plan_line(p.model, p.joint_names, 'flange_tip', p.spec.poses['p1'],
                     [1.317, 0.0, 0.294], 0.2, 0.5, 0.01)
    L = controller_limits(p)
    lim = NodeLimits(p.position_limits, L.velocity_max, L.acceleration_max)
    return p, line, lim, optimise(line.trajectory, RigidDynamics(p.model, p.dyn.B), p.model,
                                  lim, CollocationSettings())


def test_the_optimised_line_keeps_the_end_points_the_duration_and_the_limits(line_result):
    p, line, lim, res = line_result
    assert res.status == 'ok'
    tr, orig = res.trajectory, line.trajectory
    np.testing.assert_array_equal(tr.times, orig.times)
    np.testing.assert_allclose(res.q[[0, -1]], orig.positions[[0, -1]], atol=1e-9)
    np.testing.assert_allclose(res.qd[[0, -1]], 0.0, atol=1e-7)
    np.testing.assert_allclose(res.qdd[[0, -1]], 0.0, atol=1e-6)
    assert np.all(np.abs(res.qd) <= lim.velocity + 1e-6)
    assert np.all(np.abs(res.qdd) <= lim.acceleration + 1e-6)
    validate(tr, p.joint_names, controller_limits(p))        # executable as a file
    # the flange stays within the 2 mm box at the check points: ≤ 2·√3 mm anywhere measured
    assert 0.0 < res.max_deviation < 2e-3 * np.sqrt(3) + 1e-4
    # the tool pitch (q2 + q3 + q5 in the x-z plane) within the 0.01 rad box, joints 1, 4, 6
    # held
    pitch = tr.positions[:, [1, 2, 4]].sum(1) - orig.positions[:, [1, 2, 4]].sum(1)
    assert np.max(np.abs(pitch)) < 0.011
    np.testing.assert_allclose(tr.positions[:, [0, 3, 5]], 0.0, atol=1e-9)


def test_an_infeasible_problem_is_a_status_and_keeps_the_original(line_result):
    """Ramps of 0.3 s: a degree-12 polynomial cannot stay within 2 mm and 0.01 rad."""
    p, _, lim, _ = line_result
    line = plan_line(p.model, p.joint_names, 'flange_tip', p.spec.poses['p1'],
                     [1.317, 0.0, 0.294], 0.2, 0.3, 0.01)
    res = optimise(line.trajectory, RigidDynamics(p.model, p.dyn.B), p.model, lim,
                   CollocationSettings(max_iter=60))
    assert res.status in ('failed', 'max_iter') and res.message
    if res.status == 'failed':
        assert res.trajectory is line.trajectory and res.max_deviation == 0.0


def test_bad_collocation_settings_are_one_line_with_the_range():
    with pytest.raises(CollocationError, match=r'N = 2: expected an integer in \[4, 40\]'):
        CollocationSettings(n_intervals=2)
    with pytest.raises(CollocationError, match=r'path tolerance -1 m'):
        CollocationSettings(path_tolerance=-1)


def test_a_numeric_dynamics_source_reaches_the_same_optimum():
    """An identified model plugs in as a numeric function (finite-difference derivatives)."""
    from flexarm_nodes.planning.casadi_dynamics import NumericDynamics

    n, tf = 6, 2.0
    t = np.linspace(0.0, tf, 101)
    s = t / tf
    q = 10 * s**3 - 15 * s**4 + 6 * s**5
    qd = (30 * s**2 - 60 * s**3 + 30 * s**4) / tf
    orig = Trajectory(('j',), t, q[:, None], qd[:, None], np.zeros((t.size, 1)))
    wide = NodeLimits(np.array([[-10.0, 10.0]]), np.array([100.0]), np.array([100.0]))
    res = optimise(orig, NumericDynamics(lambda q, qd, qdd: qdd, 1), _one_joint_model(),
                   wide, CollocationSettings(n_intervals=n, path_tolerance=None,
                                             frame='tip', tol=1e-10))
    assert res.status == 'ok'
    np.testing.assert_allclose(res.q[:, 0], _kkt_optimum(n, tf), atol=1e-5)
