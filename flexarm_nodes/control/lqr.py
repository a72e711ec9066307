"""Discrete LQR and the Moore–Penrose disturbance feed-forward ([DelayKF] §4).

LQR: minimise Σ z_kᵀ Q z_k + u_kᵀ R u_k for z_{k+1} = Φ z_k + Γ̄ u_k. With P the stabilising
solution of the discrete algebraic Riccati equation

    P = Φᵀ P Φ − Φᵀ P Γ̄ (R + Γ̄ᵀ P Γ̄)⁻¹ Γ̄ᵀ P Φ + Q

the gain is K = (R + Γ̄ᵀ P Γ̄)⁻¹ Γ̄ᵀ P Φ and u = −K z.

Feed-forward: with u = −K z − K_f f the disturbance enters the closed loop as
(Γ_f − Γ̄ K_f) f; the least-squares minimum-norm choice is K_f = Γ̄⁺ Γ_f (Moore–Penrose).

Which state the weight Q acts on (`COSTS`, [DelayKF] §2.4/§4; the paper's transform eq. 16 is
lost in the text copy, and both standard readings of it are delay-free):

- ``delay_free``: Q on z_k = x_k + Σ_j Φ^{−(j+1)} Γ u_{k−h+j} = Φ^{−h} x̂_{k+h|k}, with
  Γ̄ = Φ^{−h} Γ (the transform of :mod:`flexarm_nodes.estimation.delay_free`). Because
  Φ^{−h} rotates every mode by −hω_iΔT and scales it by e^{+ζ_iω_i hΔT}, Q0·I on z weights
  the modes differently for every h.
- ``predicted``: Q on the predicted state w_k = Φ^h z_k = x̂_{k+h|k}, for which
  w_{k+1} = Φ w_k + Γ u_k + Φ^h Γ_f f_k. The weight on z is Q_z = (Φ^h)ᵀ Q Φ^h, the design is
  the delay-free one shifted by h: K_h = K_0 Φ^h, P_h = (Φ^h)ᵀ P_0 Φ^h, closed-loop poles
  eig(Φ − Γ̄ K_h) = eig(Φ − Γ K_0); the feed-forward cancels in w: K_f = (Φ^h Γ̄)⁺ Φ^h Γ_f
  = Γ⁺ Φ^h Γ_f.
"""
from __future__ import annotations

import numpy as np
import scipy.linalg

from flexarm_nodes.control.errors import ControlConfigError, DesignError

COSTS = ('delay_free', 'predicted')


def dlqr(Phi: np.ndarray, Gamma: np.ndarray, Q: np.ndarray,
         R: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(K, P) of the module docstring; raises DesignError if the DARE has no stabilising
    solution (e.g. an unstable mode the input cannot reach)."""
    Phi, Gamma = np.atleast_2d(Phi), np.atleast_2d(Gamma)
    n, m = Gamma.shape
    if Phi.shape != (n, n) or np.shape(Q) != (n, n) or np.shape(R) != (m, m):
        raise DesignError(f'dlqr: shapes Φ {Phi.shape}, Γ {Gamma.shape}, Q {np.shape(Q)}, '
                          f'R {np.shape(R)} do not fit')
    try:
        P = scipy.linalg.solve_discrete_are(Phi, Gamma, Q, R)
    except (np.linalg.LinAlgError, ValueError) as err:
        raise DesignError(f'discrete Riccati equation has no stabilising solution: {err}'
                          ) from err
    K = np.linalg.solve(R + Gamma.T @ P @ Gamma, Gamma.T @ P @ Phi)
    return K, P


def feedforward_gain(Gamma_bar: np.ndarray, Gamma_f: np.ndarray) -> np.ndarray:
    """K_f = Γ̄⁺ Γ_f (minimum-norm least squares of Γ̄ K_f = Γ_f)."""
    return np.linalg.pinv(np.atleast_2d(Gamma_bar)) @ np.atleast_2d(Gamma_f)


def feedforward_residual(Gamma_bar: np.ndarray, Gamma_f: np.ndarray) -> float:
    """‖Γ_f − Γ̄ K_f‖ / ‖Γ_f‖ (Frobenius): the share of the disturbance's input that the
    actuators cannot cancel, whatever the estimate (0: fully cancellable; 1: orthogonal)."""
    G, F = np.atleast_2d(Gamma_bar), np.atleast_2d(Gamma_f)
    norm = float(np.linalg.norm(F))
    if norm == 0.0:
        return 0.0
    return float(np.linalg.norm(F - G @ feedforward_gain(G, F)) / norm)


def delay_design(Phi: np.ndarray, Gamma_bar: np.ndarray, Gamma_f: np.ndarray, h: int,
                 Q: np.ndarray, R: np.ndarray, cost: str = 'delay_free'
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(K, P, K_f) on the delay-free model (Φ, Γ̄ = Φ^{−h}Γ) for the cost of the module
    docstring: Q on z ('delay_free') or on x̂_{k+h} = Φ^h z ('predicted')."""
    if cost not in COSTS:
        raise ControlConfigError(f'lqr_cost = {cost!r}: expected one of ' + ', '.join(COSTS))
    if cost == 'predicted' and h:
        Ph = np.linalg.matrix_power(np.asarray(Phi, dtype=float), int(h))
        K, P = dlqr(Phi, Gamma_bar, Ph.T @ Q @ Ph, R)
        return K, P, feedforward_gain(Ph @ Gamma_bar, Ph @ np.atleast_2d(Gamma_f))
    K, P = dlqr(Phi, Gamma_bar, Q, R)
    return K, P, feedforward_gain(Gamma_bar, Gamma_f)
