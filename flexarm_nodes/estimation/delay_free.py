"""Delay-free transform of a discrete system with an h-sample input delay ([DelayKF] §2.4).

Delayed system (the input computed at step k acts at step k + h):

    x_{k+1} = Φ x_k + Γ u_{k−h} + Γ_f f_k,   y_k = C x_k + D u_{k−h} + D_f f_k

With the transformation (Φ invertible, as for any discretised continuous system)

    z_k = x_k + S_k,   S_k = Σ_{j=0}^{h−1} Φ^{−(j+1)} Γ u_{k−h+j}

the delay disappears from the state equation:

    z_{k+1} = Φ z_k + Γ̄ u_k + Γ_f f_k,   Γ̄ = Φ^{−h} Γ

and the measurement becomes y_k = C z_k + D_f f_k + (D u_{k−h} − C S_k), the bracket being
known from the input history. Controllers designed on (Φ, Γ̄) act on z (LQR, [DelayKF] §4).
"""
from __future__ import annotations

from collections import deque

import numpy as np

from flexarm_nodes.estimation.errors import EstimatorConfigError


class InputHistory:
    """The last h computed inputs u_{k−h} .. u_{k−1} (zeros before the first)."""

    def __init__(self, h: int, n_inputs: int) -> None:
        if h < 0:
            raise EstimatorConfigError(f'input delay h = {h}: must be >= 0 samples')
        self.h, self.n = int(h), int(n_inputs)
        self._buf: deque[np.ndarray] = deque([np.zeros(self.n)] * self.h, maxlen=self.h)

    def reset(self) -> None:
        self._buf = deque([np.zeros(self.n)] * self.h, maxlen=self.h)

    def pending(self) -> list[np.ndarray]:
        """[u_{k−h}, ..., u_{k−1}] (oldest first)."""
        return list(self._buf)

    def applied(self) -> np.ndarray:
        """u_{k−h}: the input acting now."""
        return self._buf[0].copy() if self.h else np.zeros(self.n)

    def push(self, u: np.ndarray) -> np.ndarray:
        """Record u_k; returns the input that acts at step k (u_{k−h}, or u_k if h = 0)."""
        u = np.asarray(u, dtype=float).reshape(self.n)
        if self.h == 0:
            return u.copy()
        out = self._buf[0].copy()
        self._buf.append(u.copy())
        return out


class DelayFreeTransform:
    """Γ̄ = Φ^{−h} Γ and S_k of the module docstring for one (Φ, Γ, h)."""

    def __init__(self, Phi: np.ndarray, Gamma: np.ndarray, h: int) -> None:
        if h < 0:
            raise EstimatorConfigError(f'input delay h = {h}: must be >= 0 samples')
        self.h = int(h)
        self.Phi = np.asarray(Phi, dtype=float)
        self.Gamma = np.asarray(Gamma, dtype=float)
        Phi_inv = np.linalg.inv(self.Phi)
        # W[j] = Φ^{−(j+1)} Γ for j = 0..h−1
        self._W = []
        P = np.eye(self.Phi.shape[0])
        for _ in range(self.h):
            P = Phi_inv @ P
            self._W.append(P @ self.Gamma)
        self.Gamma_bar = (np.linalg.matrix_power(Phi_inv, self.h) @ self.Gamma
                          if self.h else self.Gamma.copy())

    def offset(self, pending: list[np.ndarray]) -> np.ndarray:
        """S_k from [u_{k−h}, ..., u_{k−1}] (oldest first)."""
        S = np.zeros(self.Phi.shape[0])
        for j, u in enumerate(pending):
            S += self._W[j] @ u
        return S

    def to_delay_free(self, x: np.ndarray, pending: list[np.ndarray]) -> np.ndarray:
        """z_k = x_k + S_k."""
        return np.asarray(x, dtype=float) + self.offset(pending)

    def from_delay_free(self, z: np.ndarray, pending: list[np.ndarray]) -> np.ndarray:
        """x_k = z_k − S_k."""
        return np.asarray(z, dtype=float) - self.offset(pending)
