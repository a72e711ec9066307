"""Iterated improved reduced system (IIRS) model reduction ([DelayKF] §5.1; Friswell,
Garvey & Penny 1995).

Partition the coordinates into masters m and slaves s, z ≈ T z_m. Guyan (static) reduction

    T_0 = [I; −K_ss⁻¹ K_sm]

ignores the slaves' inertia; IRS adds it as a correction, and iterating the correction with
the current reduced matrices M_i = T_iᵀ M T_i, K_i = T_iᵀ K T_i gives IIRS:

    T_{i+1} = T_0 + S M T_i M_i⁻¹ K_i,   S = [[0, 0], [0, K_ss⁻¹]].

At convergence the reduced model's eigenvalues are the n_m lowest eigenvalues of the full
model (the master set must be able to represent those modes). Damping and inputs reduce
with the same T: D_r = Tᵀ D T, B_r = Tᵀ B, outputs C_r = C T.
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from flexarm_nodes.errors import ModelError


@dataclass(frozen=True)
class Reduction:
    """T (n, n_m) with z ≈ T z_m; reduced matrices; iterations used; converged flag;
    last relative change of the reduced eigenvalues."""

    T: np.ndarray
    M: np.ndarray
    K: np.ndarray
    masters: tuple[int, ...]
    iterations: int
    converged: bool
    change: float

    def reduce(self, A: np.ndarray) -> np.ndarray:
        """Tᵀ A T (a damping matrix) or Tᵀ A (an input matrix with n rows)."""
        A = np.asarray(A, dtype=float)
        return self.T.T @ A @ self.T if A.shape == (self.T.shape[0],) * 2 else self.T.T @ A


def _split(n: int, masters: Sequence[int]) -> tuple[np.ndarray, np.ndarray]:
    m = np.array(list(masters), dtype=int)
    if len(set(m.tolist())) != len(m) or np.any(m < 0) or np.any(m >= n) or len(m) == 0:
        raise ModelError(f'iirs: masters {list(masters)}: expected distinct indices in 0..{n-1}')
    s = np.setdiff1d(np.arange(n), m)
    return m, s


def guyan(M: np.ndarray, K: np.ndarray, masters: Sequence[int]) -> np.ndarray:
    """Static (Guyan) transformation T_0 (n, n_m)."""
    n = K.shape[0]
    m, s = _split(n, masters)
    T = np.zeros((n, len(m)))
    T[m, np.arange(len(m))] = 1.0
    T[s] = -scipy.linalg.solve(K[np.ix_(s, s)], K[np.ix_(s, m)], assume_a='sym')
    return T


def _sorted_eig(Kr: np.ndarray, Mr: np.ndarray) -> np.ndarray:
    return np.sort(scipy.linalg.eigh(0.5 * (Kr + Kr.T), 0.5 * (Mr + Mr.T), eigvals_only=True))


def iirs(M: np.ndarray, K: np.ndarray, masters: Sequence[int], max_iterations: int = 50,
         tol: float = 1e-12) -> Reduction:
    """IIRS reduction onto `masters` (module docstring). Iterates until the reduced
    eigenvalues change by less than tol (relative) or max_iterations (0 = Guyan)."""
    M = np.asarray(M, dtype=float)
    K = np.asarray(K, dtype=float)
    n = K.shape[0]
    m, s = _split(n, masters)
    lu = scipy.linalg.cho_factor(K[np.ix_(s, s)])
    T0 = guyan(M, K, masters)
    T = T0
    Mr, Kr = T.T @ M @ T, T.T @ K @ T
    lam = _sorted_eig(Kr, Mr)
    change, it, converged = np.inf, 0, max_iterations == 0
    while it < max_iterations:
        it += 1
        corr = (M @ T) @ np.linalg.solve(Mr, Kr)
        Tn = T0.copy()
        Tn[s] += scipy.linalg.cho_solve(lu, corr[s])
        T = Tn
        Mr, Kr = T.T @ M @ T, T.T @ K @ T
        lam_n = _sorted_eig(Kr, Mr)
        scale = np.maximum(np.abs(lam_n), np.max(np.abs(lam_n)) * 1e-8)
        change = float(np.max(np.abs(lam_n - lam) / scale))
        lam = lam_n
        if change < tol:
            converged = True
            break
    Mr = 0.5 * (Mr + Mr.T)
    Kr = 0.5 * (Kr + Kr.T)
    return Reduction(T, Mr, Kr, tuple(int(i) for i in m), it, converged, change)
