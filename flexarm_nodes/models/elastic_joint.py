"""Dynamics of a joint-elastic serial arm (the flexible-joint model; ROS-free).

Every joint is a motor coupled through a torsional spring–damper to its link. All motor
quantities are reflected to the link side of the gear (ratio N): motor angle θ = θ_m / N
[rad], motor torque τ = N τ_m [N·m], rotor inertia B = N² J_m [kg·m²]; K, D [N·m/rad,
N·m·s/rad] are the joint's torsional stiffness and damping between the gear output and the
link, and f the friction on the motor side ([Liang2024] eq. 3, models/elastic_joint_friction.py):

    link:   M(q) q̈ + C(q, q̇) q̇ + g(q) = τ_s + Σ J_lᵀ f_l,      τ_s = K (θ − q) + D (θ̇ − q̇)
    motor:  B θ̈ + f(θ̇) + τ_s = τ

with M, C, g the rigid-body dynamics of the links by pinocchio (ABA for q̈, CRBA for M,
RNEA for the inverse dynamics; the rotor inertia is *not* armature of the link model). The
state is [q, θ, q̇, θ̇]; what the plant reports as joint positions are the motor angles θ
(a motor encoder divided by the gear ratio), the link angles q are what the flange IMU and
the frames see.

Linearised coordinates z = [θ; η] with η = q − θ the joint deflection (so the "joints" of
:class:`~flexarm_nodes.models.linear.LinearModel` are the motors and their diagonal mass is
the B + M_jj a motor feels at low frequency):

    M_z = [[B + M, M], [M, M]],   K_z = [[G, G], [G, K + G]],   D_z = [[0, 0], [0, D]]

with G = ∂g/∂q (pinocchio's gravity derivatives). Clamped modes (motors locked, θ fixed)
solve (K + G) φ = ω² M φ; with the motors free the 2n × 2n problem has n zero modes (rigid
motion) and n elastic ones.
"""
from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import scipy.linalg

from flexarm_nodes.errors import ModelError
from flexarm_nodes.models.elastic_joint_spec import ElasticJointSpec
from flexarm_nodes.models.finite_segment import ArmModel, build_model, pin_inertia
from flexarm_nodes.models.pose_modes import PoseModes


def build_arm(spec: ElasticJointSpec) -> ArmModel:
    """The pinocchio model of the links: the finite-segment builder's rigid chain with no
    armature (the rotors are on the motor side) and the payload added to the last link."""
    arm = build_model(spec.arm)
    m = arm.model
    m.armature = np.zeros(m.nv)
    if spec.payload.mass > 0:
        last = m.frames[arm.link_tip[spec.arm.joints[-1].link.name]].parentJoint
        m.appendBodyToJoint(last, pin_inertia(spec.payload), pin.SE3.Identity())
    return arm


class ElasticJointDynamics:
    """The equations of the module docstring for one robot file (no state of its own)."""

    def __init__(self, spec: ElasticJointSpec) -> None:
        self.spec = spec
        self.arm = build_arm(spec)
        self.model = self.arm.model
        self.data = self.model.createData()
        self.n = self.model.nv
        self.K = np.asarray(spec.stiffness, dtype=float).copy()
        self.D = np.asarray(spec.damping, dtype=float).copy()
        self.B = np.asarray(spec.reflected_inertia, dtype=float).copy()
        self.friction = spec.friction
        self._lower = np.tril_indices(self.n, -1)

    # ------------------------------------------------------------ rigid-body pieces
    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """M(q) of the links (CRBA, symmetrised) [kg·m²]."""
        M = pin.crba(self.model, self.data, np.asarray(q, dtype=float)).copy()
        M[self._lower] = M.T[self._lower]
        return M

    def gravity(self, q: np.ndarray) -> np.ndarray:
        """g(q) [N·m] of the links."""
        return pin.computeGeneralizedGravity(self.model, self.data,
                                             np.asarray(q, dtype=float)).copy()

    def spring_torque(self, q, theta, v, w) -> np.ndarray:
        """τ_s = K (θ − q) + D (θ̇ − q̇) [N·m], what the joint passes to its link."""
        return self.K * (theta - q) + self.D * (w - v)

    def accelerations(self, q, theta, v, w, tau, fext=None) -> tuple[np.ndarray, np.ndarray]:
        """(q̈, θ̈) [rad/s²] at state (q, θ, q̇, θ̇) under motor torques τ and pinocchio
        external forces fext (joint-local; None: none)."""
        ts = self.spring_torque(q, theta, v, w)
        if fext is None:
            qdd = pin.aba(self.model, self.data, q, v, ts)
        else:
            qdd = pin.aba(self.model, self.data, q, v, ts, fext)
        wd = (tau - self.friction.torque(w) - ts) / self.B
        return qdd, wd

    # ------------------------------------------------------------ statics and energy
    def link_rest(self, theta: np.ndarray, guess: np.ndarray | None = None) -> np.ndarray:
        """Link angles q at rest with the motors at θ: K (θ − q) = g(q), by Newton with
        pinocchio's gravity derivatives (from `guess`, default θ). ModelError if the joints
        are too soft to carry the arm there."""
        th = np.asarray(theta, dtype=float)
        q = th.copy() if guess is None else np.asarray(guess, dtype=float).copy()
        for _ in range(50):
            r = self.K * (th - q) - self.gravity(q)
            G = pin.computeGeneralizedGravityDerivatives(self.model, self.data, q)
            step = np.linalg.solve(np.diag(self.K) + G, r)
            q += step
            if not np.all(np.isfinite(step)):
                break
            if np.max(np.abs(step)) < 1e-14:
                return q
        raise ModelError(f'{self.spec.arm.name}: static equilibrium of the links did not '
                         f'converge with the motors at {th.tolist()} (joints too soft?)')

    def energy(self, q, theta, v, w) -> float:
        """½ q̇ᵀ M q̇ + ½ Σ B θ̇² + V_gravity(q) + ½ Σ K (θ − q)² [J]."""
        kin = pin.computeKineticEnergy(self.model, self.data, q, v)
        pot = pin.computePotentialEnergy(self.model, self.data, q)
        e = theta - q
        return float(kin + 0.5 * np.dot(self.B, w * w) + pot + 0.5 * np.dot(self.K, e * e))

    # ------------------------------------------------------------ linearisation
    def linear_matrices(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(M_z, D_z, K_z) over z = [θ; η] at link configuration q at rest (module
        docstring; friction is not linearised)."""
        n = self.n
        M = self.mass_matrix(q)
        G = pin.computeGeneralizedGravityDerivatives(self.model, self.data,
                                                     np.asarray(q, dtype=float)).copy()
        G = 0.5 * (G + G.T)
        Mz = np.block([[np.diag(self.B) + M, M], [M, M]])
        Kz = np.block([[G, G], [G, np.diag(self.K) + G]])
        Dz = np.zeros((2 * n, 2 * n))
        Dz[n:, n:] = np.diag(self.D)
        return Mz, Dz, Kz

    def modes(self, q: np.ndarray, name: str = '', test: bool = False) -> PoseModes:
        """Natural frequencies at link configuration q (see :class:`PoseModes`)."""
        n = self.n
        Mz, _, Kz = self.linear_matrices(q)
        two_pi = 2.0 * math.pi
        w2, _ = scipy.linalg.eigh(Kz[n:, n:], Mz[n:, n:])
        locked = np.sqrt(np.clip(w2, 0.0, None)) / two_pi
        w2f = scipy.linalg.eigh(Kz, Mz, eigvals_only=True)
        free = np.sort(np.sqrt(np.clip(w2f, 0.0, None)))[n:] / two_pi
        Mjj = np.diag(Mz[n:, n:])
        single_locked = np.sqrt(self.K / Mjj) / two_pi
        single_free = np.sqrt(self.K * (1.0 / self.B + 1.0 / Mjj)) / two_pi
        return PoseModes(name, np.asarray(q, dtype=float).copy(), locked, free,
                         single_locked, single_free, test)

    def fastest_rate(self, poses) -> float:
        """The largest |eigenvalue| [1/s] the integrator must resolve over `poses` (link
        configurations): the highest free-motor mode ω_max, and the fastest real decay rates
        of the motor side (friction slope and spring damping over B) and of the link side
        (D over the smallest link inertia)."""
        rate = 0.0
        slope = self.friction.max_slope()
        for q in poses:
            Mz, _, Kz = self.linear_matrices(q)
            w2 = scipy.linalg.eigh(Kz, Mz, eigvals_only=True)
            Minv_diag = np.diag(np.linalg.inv(self.mass_matrix(q)))
            rate = max(rate, math.sqrt(max(float(w2.max()), 0.0)),
                       float(np.max((slope + self.D) / self.B)),
                       float(np.max(self.D * (Minv_diag + 1.0 / self.B))))
        return rate
