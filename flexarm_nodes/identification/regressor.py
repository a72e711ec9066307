"""The linear-in-parameters model of a rigid serial arm with rotors and eq. 3 friction.

    τ = Y(q, q̇, q̈) δ,   Y = [Y_rb | diag(q̈) | Y_f],   δ = [δ_1 … δ_n | B | φ]

- Y_rb: pinocchio's ``computeJointTorqueRegressor`` (rigid links), with per link
  δ_k = [m, m c_x, m c_y, m c_z, I_xx, I_xy, I_yy, I_xz, I_yz, I_zz], the inertia about the
  joint frame's origin (pinocchio's ``Inertia.toDynamicParameters`` order).
- B_j: the rotor inertia reflected to the joint (armature), column q̈_j.
- φ_j = [F_c1, F_v1, F_c2, F_v2] of [Liang2024] eq. 3 (models/elastic_joint_friction.py):
  for ω_s ≤ |q̇| < ω_l the columns [sign q̇, q̇, 0, 0], for |q̇| ≥ ω_l [0, 0, sign q̇, q̇],
  and in flexarm's sticking zone |q̇| < ω_s [q̇/ω_s, q̇, 0, 0] (f is linear there, through
  f(±ω_s)). The thresholds ω_s, ω_l are fixed beforehand, as in [Liang2024], which takes
  them as pre-identified; a joint with ω_l = inf has one regime (its regime-2 columns are 0).

Which angle: like [Liang2024], who identifies a rigid model from motor encoders and motor
torques, q here is the motor angle θ of the joint-elastic plant (docs/ind6.md) and τ the
motor torque. The rigid approximation drops the spring deflection η = q_link − θ (about
g/K: 1e-3 rad on the shoulder of ind6) and the link's vibration; docs/identification.md
gives the torque error it leaves.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin
import scipy.linalg

from flexarm_nodes.identification.errors import IdentificationError

INERTIAL = ('m', 'mcx', 'mcy', 'mcz', 'Ixx', 'Ixy', 'Iyy', 'Ixz', 'Iyz', 'Izz')
FRICTION = ('Fc1', 'Fv1', 'Fc2', 'Fv2')


@dataclass(frozen=True)
class FrictionThresholds:
    """Per joint: sticking-zone half width ω_s > 0 and regime-2 speed ω_l (inf: one
    regime) [rad/s]."""

    stick_speed: np.ndarray
    regime2_speed: np.ndarray


class RigidRegressor:
    """Y(q, q̇, q̈) for one pinocchio model (module docstring); `friction`=False leaves the
    friction columns out."""

    def __init__(self, model: pin.Model, thresholds: FrictionThresholds,
                 friction: bool = True) -> None:
        self.model = model
        self.data = model.createData()
        self.n = model.nv
        self.thresholds = thresholds
        self.friction = friction
        links = [model.names[i] for i in range(1, model.njoints)]
        names = [f'{lk}.{p}' for lk in links for p in INERTIAL]
        names += [f'{lk}.rotor' for lk in links]
        if friction:
            names += [f'{lk}.{p}' for lk in links for p in FRICTION]
        self.names = tuple(names)
        self.n_params = len(names)
        self.n_inertial = 10 * self.n

    def rows(self, q, qd, qdd) -> np.ndarray:
        """Y at one sample, (n, n_params)."""
        q, qd, qdd = (np.asarray(x, dtype=float) for x in (q, qd, qdd))
        Y = pin.computeJointTorqueRegressor(self.model, self.data, q, qd, qdd)
        parts = [Y, np.diag(qdd)]
        if self.friction:
            parts.append(self.friction_columns(qd))
        return np.hstack(parts)

    def friction_columns(self, qd: np.ndarray) -> np.ndarray:
        """The (n, 4n) block of eq. 3 at joint speeds q̇ (module docstring)."""
        n = self.n
        ws, wl = self.thresholds.stick_speed, self.thresholds.regime2_speed
        a, s = np.abs(qd), np.sign(qd)
        fast = a >= wl
        coulomb1 = np.where(a < ws, qd / ws, s)
        F = np.zeros((n, 4 * n))
        idx = np.arange(n)
        F[idx, 4 * idx] = np.where(fast, 0.0, coulomb1)
        F[idx, 4 * idx + 1] = np.where(fast, 0.0, qd)
        F[idx, 4 * idx + 2] = np.where(fast, s, 0.0)
        F[idx, 4 * idx + 3] = np.where(fast, qd, 0.0)
        return F

    def stack(self, Q: np.ndarray, QD: np.ndarray, QDD: np.ndarray) -> np.ndarray:
        """W = [Y(t_1); …; Y(t_N)] for samples (N, n) each, (N n, n_params), rows ordered
        sample by sample (joint 1..n of t_1, then t_2, …)."""
        Q, QD, QDD = (np.atleast_2d(np.asarray(x, dtype=float)) for x in (Q, QD, QDD))
        if not Q.shape == QD.shape == QDD.shape or Q.shape[1] != self.n:
            raise IdentificationError(f'samples: shapes {Q.shape}, {QD.shape}, {QDD.shape}: '
                                      f'expected three (N, {self.n}) arrays')
        return np.vstack([self.rows(Q[k], QD[k], QDD[k]) for k in range(Q.shape[0])])


@dataclass(frozen=True)
class BaseParameters:
    """β = K δ (base parameters from the full vector) with W_b = W[:, columns] the base
    regressor: W δ = W_b β for every trajectory. Found by QR with column pivoting of a
    regressor stacked at random states, W P = Q [R11 R12], K = P-ordered [I, R11⁻¹ R12]."""

    columns: np.ndarray       # indices of the base columns in the full vector, (r,)
    K: np.ndarray             # (r, n_params)
    names: tuple[str, ...]    # the leading full parameter of each base combination

    @property
    def rank(self) -> int:
        return int(self.columns.size)

    def of(self, delta: np.ndarray) -> np.ndarray:
        """β of a full parameter vector δ."""
        return self.K @ np.asarray(delta, dtype=float)

    def regressor(self, W: np.ndarray) -> np.ndarray:
        """W_b from a full stacked regressor W."""
        return W[:, self.columns]


def random_states(n: int, count: int, rng: np.random.Generator, position_limits,
                  speed: float = 3.0, accel: float = 10.0) -> tuple[np.ndarray, ...]:
    """`count` random (q, q̇, q̈) within the position limits (count, n) each, speeds up to
    `speed` [rad/s] (so every friction regime is visited) and accelerations up to `accel`."""
    lim = np.asarray(position_limits, dtype=float)
    Q = rng.uniform(lim[:, 0], lim[:, 1], size=(count, n))
    QD = rng.uniform(-speed, speed, size=(count, n))
    QDD = rng.uniform(-accel, accel, size=(count, n))
    return Q, QD, QDD


def base_parameters(reg: RigidRegressor, position_limits, samples: int = 300,
                    seed: int = 0, rtol: float = 1e-8) -> BaseParameters:
    """The base parameters of `reg` (BaseParameters docstring); a column whose pivot is
    below `rtol` times the largest one is dependent."""
    rng = np.random.default_rng(seed)
    W = reg.stack(*random_states(reg.n, samples, rng, position_limits))
    scale = np.linalg.norm(W, axis=0)
    null = scale <= rtol * scale.max()      # columns that are zero up to rounding
    scale[null] = 1.0
    Ws = W / scale
    Ws[:, null] = 0.0
    _, R, perm = scipy.linalg.qr(Ws, mode='economic', pivoting=True)
    d = np.abs(np.diag(R))
    r = int(np.sum(d > rtol * d[0]))
    R11, R12 = R[:r, :r], R[:r, r:]
    # scaled: Ws[:, perm] = Q [R11 R12]; W = Ws diag(scale) → β_i = δ_bi + Σ X_ij δ_dj
    X = scipy.linalg.solve_triangular(R11, R12)
    K = np.zeros((r, reg.n_params))
    base, dep = perm[:r], perm[r:]
    K[np.arange(r), base] = 1.0
    K[:, dep] = X * scale[dep][None, :] / scale[base][:, None]
    order = np.argsort(base)
    return BaseParameters(base[order], K[order], tuple(reg.names[i] for i in base[order]))


def true_parameters(model: pin.Model, rotor: np.ndarray, friction=None) -> np.ndarray:
    """δ of a pinocchio model (its link inertias), rotor inertias B [kg·m²] and, if given,
    a PiecewiseFriction (eq. 3 per joint)."""
    parts = [model.inertias[i].toDynamicParameters() for i in range(1, model.njoints)]
    parts.append(np.asarray(rotor, dtype=float))
    if friction is not None:
        parts.append(np.column_stack([friction.coulomb1, friction.viscous1,
                                      friction.coulomb2, friction.viscous2]).ravel())
    return np.concatenate(parts)
