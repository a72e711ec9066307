"""Discrete LQR and the Moore–Penrose disturbance feed-forward (seed 001 §4).

LQR: minimise Σ z_kᵀ Q z_k + u_kᵀ R u_k for z_{k+1} = Φ z_k + Γ̄ u_k. With P the stabilising
solution of the discrete algebraic Riccati equation

    P = Φᵀ P Φ − Φᵀ P Γ̄ (R + Γ̄ᵀ P Γ̄)⁻¹ Γ̄ᵀ P Φ + Q

the gain is K = (R + Γ̄ᵀ P Γ̄)⁻¹ Γ̄ᵀ P Φ and u = −K z.

Feed-forward: with u = −K z − K_f f the disturbance enters the closed loop as
(Γ_f − Γ̄ K_f) f; the least-squares minimum-norm choice is K_f = Γ̄⁺ Γ_f (Moore–Penrose).
"""
from __future__ import annotations

import numpy as np
import scipy.linalg

from flexarm_nodes.control.errors import DesignError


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
