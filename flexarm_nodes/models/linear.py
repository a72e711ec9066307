"""Linearised plant dynamics about a configuration at rest (ROS-free value type).

Second-order form over all generalised coordinates z = [q (actuated joints); η (elastic)]:

    M z̈ + D ż + K z = B u + ...,   u = [τ (joint torques, N·m); V (PZT voltages, V)]

Outputs (small-signal, about the linearisation point):

    strain  = C_strain z                 [µε]   (deviation from the static strain)
    accel   = C_accel_acc z̈ + C_accel_disp z   [m/s²] (accelerometer frame)

Consumers (estimator, damping, model-based controllability) condense it as they need; the
joint-acceleration form is what velocity-controlled joints see.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg


@dataclass(frozen=True)
class LinearModel:
    """Linearisation of a plant at configuration q (joints at rest, elastic at equilibrium).

    n_joints: number of actuated joints (first entries of z); the rest are elastic.
    M, D, K: (n, n) mass [kg·m² …], damping, stiffness matrices in z.
    B: (n, n_joints + n_pzt) input matrix for u = [τ; V].
    C_strain: (n_gauges, n) strain per unit z [µε/unit].
    C_accel_acc, C_accel_disp: (3, n) accelerometer output maps (zeros if no accelerometer).
    q: the configuration [rad]; elastic_names / gauge_names / pzt_names name the entries.
    """

    q: np.ndarray
    n_joints: int
    M: np.ndarray
    D: np.ndarray
    K: np.ndarray
    B: np.ndarray
    C_strain: np.ndarray
    C_accel_acc: np.ndarray
    C_accel_disp: np.ndarray
    elastic_names: tuple[str, ...]
    gauge_names: tuple[str, ...]
    pzt_names: tuple[str, ...] = ()

    @property
    def n(self) -> int:
        return self.M.shape[0]

    @property
    def joints(self) -> slice:
        return slice(0, self.n_joints)

    @property
    def elastic(self) -> slice:
        return slice(self.n_joints, self.n)

    def clamped_modes(self) -> tuple[np.ndarray, np.ndarray]:
        """Natural frequencies [Hz] and mass-normalised mode shapes (elastic coordinates)
        with the actuated joints clamped: K_ee φ = ω² M_ee φ."""
        e = self.elastic
        w2, phi = scipy.linalg.eigh(self.K[e, e], self.M[e, e])
        return np.sqrt(np.clip(w2, 0.0, None)) / (2 * np.pi), phi

    def joint_accel_form(self) -> tuple[np.ndarray, ...]:
        """Elastic dynamics driven by joint accelerations a = q̈ and PZT voltages V:

            M_ee η̈ + D_ee η̇ + K_ee η = G a + B_V V,   G = −M_ej,  B_V = B_e,pzt.

        Returns (M_ee, D_ee, K_ee, G, B_V). (Stiffness/damping coupling to q is dropped: joints
        are velocity-controlled, their position enters only through q.)
        """
        e, j = self.elastic, self.joints
        return (self.M[e, e], self.D[e, e], self.K[e, e], -self.M[e, j],
                self.B[e, self.n_joints:])

    def strain_per_acceleration(self) -> np.ndarray:
        """S[g, j] = C_ε,e K_ee⁻¹ G [µε/(rad/s²)]: the quasi-static gauge strain per unit joint
        acceleration. By the reciprocity of collocated input and output it is also the sign
        and size of joint j's leverage on the vibration gauge g sees."""
        _, _, K, G, _ = self.joint_accel_form()
        return self.C_strain[:, self.elastic] @ np.linalg.solve(K, G)

    def state_space(self) -> tuple[np.ndarray, np.ndarray]:
        """Continuous first-order form ẋ = A x + B_c u with x = [z; ż]."""
        n = self.n
        Minv = np.linalg.inv(self.M)
        A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ self.K, -Minv @ self.D]])
        Bc = np.vstack([np.zeros((n, self.B.shape[1])), Minv @ self.B])
        return A, Bc
