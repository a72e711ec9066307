"""Rigid-body inverse dynamics and forward kinematics of a serial revolute chain written in
casadi, from a pinocchio model (pinocchio has no casadi bindings here). ROS-free.

Recursive Newton–Euler (Featherstone, "Rigid Body Dynamics Algorithms" §5.3), every quantity
in its joint's frame; spatial motions (v, ω) and forces (f, n) with the linear part at the
frame origin. For joint i with parent λ(i), placement (R_i, p_i) = jointPlacements[i] ·
Rot(a_i, q_i) of frame i in frame λ(i), axis a_i:

    v_i = X_i v_λ + a_i q̇_i,    a_i = X_i a_λ + a_i q̈_i + v_i ×ₘ (a_i q̇_i),   a_0 = (−g, 0)
    f_i = I_i a_i + v_i ×* (I_i v_i),   τ_i = a_iᵀ n_i,   f_λ += X_iᵀ f_i

with X_i (v, ω) = (Rᵀ (v + ω × p), Rᵀ ω), I (v, ω) = (m v − m c × ω, m c × v + (I_c − m [c]ₓ²) ω)
and the inverse force transform (f, n) ↦ (R f, R n + p × R f). The result equals pinocchio's
``rnea`` (test/unit/planning/test_casadi_dynamics.py checks it to 1e-9).

Dynamics sources for the collocation planner (planning/collocation.py) are objects with
``symbolic(q, qd, qdd) -> τ`` (casadi) and a ``name``: :class:`RigidDynamics` (the robot
file's rigid link parameters, optionally with the rotor inertias as armature) or
:class:`NumericDynamics` (any numeric ``inverse_dynamics(q, qd, qdd)``, e.g. an identified
model, wrapped as a casadi callback with finite-difference derivatives).
"""
from __future__ import annotations

from collections.abc import Callable

import casadi as ca
import numpy as np
import pinocchio as pin

from flexarm_nodes.planning.errors import PlanningConfigError

_AXES = {'JointModelRX': (1.0, 0.0, 0.0), 'JointModelRY': (0.0, 1.0, 0.0),
         'JointModelRZ': (0.0, 0.0, 1.0)}


def joint_axes(model: pin.Model) -> list[np.ndarray]:
    """The unit axis of each joint of a chain of revolute joints (PlanningConfigError for any
    other joint type)."""
    axes = []
    for i in range(1, model.njoints):
        j = model.joints[i]
        kind = j.shortname()
        if kind in _AXES:
            axes.append(np.array(_AXES[kind]))
        elif kind == 'JointModelRevoluteUnaligned':
            axes.append(np.asarray(j.extract().axis, dtype=float).reshape(3))
        else:
            raise PlanningConfigError(f'joint {model.names[i]}: type {kind}; the casadi '
                                      'dynamics handle revolute joints only')
    return axes


def _rot(axis: np.ndarray, angle) -> ca.SX:
    """Rodrigues: R = I + sin φ [a]ₓ + (1 − cos φ) [a]ₓ²."""
    K = ca.SX(_skew_np(axis))
    return ca.SX.eye(3) + ca.sin(angle) * K + (1 - ca.cos(angle)) * (K @ K)


def _skew_np(a) -> np.ndarray:
    return np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])


def _placements(model: pin.Model, axes, q):
    """(R_i, p_i) of each joint frame in its parent's, at the symbolic q."""
    out = []
    for i in range(1, model.njoints):
        M = model.jointPlacements[i]
        out.append((ca.SX(M.rotation) @ _rot(axes[i - 1], q[i - 1]),
                    ca.SX(M.translation)))
    return out


def rnea(model: pin.Model, q, qd, qdd, armature=None, gravity: bool = True):
    """τ = M(q) q̈ + C(q, q̇) q̇ + g(q) (+ armature ∘ q̈) of `model` as a casadi expression of
    the casadi vectors q, qd, qdd (module docstring). Chains only: parents[i] = i − 1."""
    n = model.nv
    for i in range(1, model.njoints):
        if model.parents[i] != i - 1:
            raise PlanningConfigError('the casadi dynamics handle serial chains only')
    axes = joint_axes(model)
    X = _placements(model, axes, q)
    g = np.asarray(model.gravity.linear, dtype=float) if gravity else np.zeros(3)
    v_par, w_par = ca.SX.zeros(3), ca.SX.zeros(3)
    a_par, al_par = ca.SX(-g), ca.SX.zeros(3)
    forces = []
    for i in range(n):
        R, p = X[i]
        Rt = R.T
        s = ca.SX(axes[i])
        v = Rt @ (v_par + ca.cross(w_par, p))
        w = Rt @ w_par + s * qd[i]
        # spatial acceleration: the parent's transformed + S q̈ + (v, ω) ×ₘ (0, S q̇)
        a = Rt @ (a_par + ca.cross(al_par, p)) + ca.cross(v, s * qd[i])
        al = Rt @ al_par + s * qdd[i] + ca.cross(w, s * qd[i])
        Ib = model.inertias[i + 1]
        m = float(Ib.mass)
        c = ca.SX(np.asarray(Ib.lever, dtype=float))
        Ic = np.asarray(Ib.inertia, dtype=float)
        Io = ca.SX(Ic - m * _skew_np(np.asarray(Ib.lever)) @ _skew_np(np.asarray(Ib.lever)))
        h_lin = m * v - m * ca.cross(c, w)
        h_ang = m * ca.cross(c, v) + Io @ w
        f = m * a - m * ca.cross(c, al) + ca.cross(w, h_lin)
        nn = m * ca.cross(c, a) + Io @ al + ca.cross(w, h_ang) + ca.cross(v, h_lin)
        forces.append([f, nn])
        v_par, w_par, a_par, al_par = v, w, a, al
    tau = [None] * n
    for i in reversed(range(n)):
        f, nn = forces[i]
        tau[i] = ca.dot(ca.SX(axes[i]), nn)
        if i > 0:
            R, p = X[i]
            fp = R @ f
            forces[i - 1][0] = forces[i - 1][0] + fp
            forces[i - 1][1] = forces[i - 1][1] + R @ nn + ca.cross(p, fp)
    out = ca.vertcat(*tau)
    if armature is not None:
        out = out + ca.SX(np.asarray(armature, dtype=float).reshape(n)) * qdd
    return out


def frame_placement(model: pin.Model, frame: str, q):
    """(R, p): world rotation and position of the pinocchio frame `frame` as casadi
    expressions of q."""
    if not model.existFrame(frame):
        raise PlanningConfigError(f'frame {frame!r}: not in the model')
    fr = model.frames[model.getFrameId(frame)]
    axes = joint_axes(model)
    X = _placements(model, axes, q)
    R, p = ca.SX.eye(3), ca.SX.zeros(3)
    for i in range(fr.parentJoint):
        Ri, pi = X[i]
        p = p + R @ pi
        R = R @ Ri
    return (R @ ca.SX(np.asarray(fr.placement.rotation, dtype=float)),
            p + R @ ca.SX(np.asarray(fr.placement.translation, dtype=float)))


def frame_position(model: pin.Model, frame: str, q):
    """World position of the pinocchio frame `frame` as a casadi expression of q."""
    return frame_placement(model, frame, q)[1]


class RigidDynamics:
    """The robot file's rigid link model (pinocchio model) as a dynamics source; `armature`
    (n,) adds B q̈ (the rotor inertias reflected to the link side) to the link torques."""

    def __init__(self, model: pin.Model, armature=None, name: str = 'rigid') -> None:
        self.model, self.name = model, name
        self.armature = None if armature is None else np.asarray(armature, float).copy()
        self.n = model.nv
        self.expandable = True

    def symbolic(self, q, qd, qdd):
        return rnea(self.model, q, qd, qdd, self.armature)


class _NumericCallback(ca.Callback):
    def __init__(self, fn: Callable, n: int) -> None:
        ca.Callback.__init__(self)
        self._fn, self._n = fn, n
        self.construct('inverse_dynamics', {'enable_fd': True})

    def get_n_in(self):
        return 3

    def get_n_out(self):
        return 1

    def get_sparsity_in(self, i):
        return ca.Sparsity.dense(self._n, 1)

    def get_sparsity_out(self, i):
        return ca.Sparsity.dense(self._n, 1)

    def eval(self, arg):
        q, qd, qdd = (np.asarray(a, dtype=float).reshape(-1) for a in arg)
        return [ca.DM(np.asarray(self._fn(q, qd, qdd), dtype=float).reshape(-1, 1))]


class NumericDynamics:
    """Any numeric inverse dynamics ``fn(q, qd, qdd) -> τ`` (n,) as a dynamics source (a
    casadi callback, derivatives by finite differences): for identified models."""

    def __init__(self, fn: Callable, n: int, name: str = 'numeric') -> None:
        self.n, self.name = int(n), name
        self._cb = _NumericCallback(fn, self.n)
        self.expandable = False

    def symbolic(self, q, qd, qdd):
        return self._cb(q, qd, qdd)
