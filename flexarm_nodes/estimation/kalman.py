"""Kalman filter for the modal state and an unknown disturbance torque ([DelayKF] §2.4–3).

The unknown disturbance f (joint torques) is a random walk, f_{k+1} = f_k + w_k with
cov(w_k) = σ_f² dt I ([DelayKF] eq. 19), and augments the delay-free state (eq. 20):

    X = [z; f],   X_{k+1} = [[Φ, Γ_f], [0, I]] X_k + [Γ_n, Γ̄_d] [u^n_k; u^d_k] + w_k
    y_k − (D_n u^n_{k−1} + D_d u^d_{k−1−h} − C S_k) = [C, D_f] X_k + v_k

u^n are known inputs acting without delay (measured joint torques or accelerations), u^d the
computed inputs that act h samples later (PZT voltages); Γ̄_d = Φ^{−h} Γ_d and S_k are those of
:mod:`flexarm_nodes.estimation.delay_free`. The measurement at step k sees the inputs held over
the last interval (zero-order hold, sampled at its end). filterpy's KalmanFilter runs the
predict/update equations ([DelayKF] eqs. 24–31); the gain converges to the steady-state gain
of the dual Riccati equation.

Steady state: the model is time-invariant, so once the covariance stops changing (every
entry's change over one step below `steady_state_tol` · √(P_ii P_jj)) the gain K and the innovation
covariance S are constant and only the state recursion remains:
x⁻ = F x + B u,  x = x⁻ + K (y − H x⁻), two mat-vecs instead of the O(n³) covariance
propagation. That switch changes the estimates by rounding only (the same K, to the
tolerance); 0 keeps the full recursion for ever. `reset()` and a new model start the
covariance recursion again.
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from filterpy.kalman import KalmanFilter

from flexarm_nodes.estimation.delay_free import DelayFreeTransform, InputHistory
from flexarm_nodes.estimation.errors import EstimatorConfigError
from flexarm_nodes.estimation.modal import DiscreteModel
from flexarm_nodes.estimation.nis import NisMonitor


@dataclass(frozen=True)
class KalmanSettings:
    """Noise model of the filter.

    process_std: std of the white process noise on each modal state per step [model units].
    disturbance_rate_std: σ_f of the random walk [N·m/√s].
    measurement_std: std of each measurement channel (strain [µε], accel [m/s²]).
    initial_disturbance_std: prior std of f [N·m]; initial_state_std: prior std of x.
    """

    process_std: float = 1e-5
    disturbance_rate_std: float = 1.0
    measurement_std: tuple[float, ...] = ()
    initial_state_std: float = 1e-3
    initial_disturbance_std: float = 1.0
    steady_state_tol: float = 1e-12


@dataclass(frozen=True)
class Estimate:
    """Filter output at step k: modal position/velocity x̂, delay-free ẑ, disturbance f̂,
    the innovation's NIS."""

    x: np.ndarray
    z: np.ndarray
    f: np.ndarray
    nis: float

    def modal(self, m: int) -> tuple[np.ndarray, np.ndarray]:
        return self.x[:m], self.x[m:]


def split_inputs(n_inputs: int, delayed: Sequence[int]) -> tuple[list[int], list[int]]:
    """Indices of the non-delayed and delayed inputs."""
    d = sorted(set(int(i) for i in delayed))
    for i in d:
        if not 0 <= i < n_inputs:
            raise EstimatorConfigError(f'delayed input index {i}: expected 0..{n_inputs - 1}')
    return [i for i in range(n_inputs) if i not in d], d


class DisturbanceKalman:
    """Augmented Kalman filter of the module docstring for one DiscreteModel."""

    def __init__(self, dm: DiscreteModel, settings: KalmanSettings, *,
                 delayed_inputs: Sequence[int] = (), h: int = 0,
                 estimate_disturbance: bool = True, nis_window: int = 500) -> None:
        self.dm, self.settings = dm, settings
        nx = dm.Phi.shape[0]
        nu = dm.Gamma_u.shape[1]
        self.nx, self.nu = nx, nu
        self.idx_n, self.idx_d = split_inputs(nu, delayed_inputs)
        self.nf = dm.Gamma_f.shape[1] if estimate_disturbance else 0
        self.delay = DelayFreeTransform(dm.Phi, dm.Gamma_u[:, self.idx_d], h)
        self.history = InputHistory(h, len(self.idx_d))
        ny = dm.C.shape[0]
        self.ny = ny
        std = np.asarray(settings.measurement_std, dtype=float)
        if std.size == 1:
            std = np.full(ny, float(std[0]))
        if std.size != ny or np.any(~np.isfinite(std)) or np.any(std <= 0):
            raise EstimatorConfigError(
                f'measurement_std: expected {ny} positive values (one per channel), got '
                f'{settings.measurement_std!r}')
        n = nx + self.nf
        F = np.eye(n)
        F[:nx, :nx] = dm.Phi
        F[:nx, nx:] = dm.Gamma_f[:, :self.nf]
        B = np.zeros((n, nu))
        B[:nx, self.idx_n] = dm.Gamma_u[:, self.idx_n]
        B[:nx, self.idx_d] = self.delay.Gamma_bar
        H = np.hstack([dm.C, dm.D_f[:, :self.nf]])
        Q = np.zeros((n, n))
        Q[:nx, :nx] = np.eye(nx) * settings.process_std ** 2
        Q[nx:, nx:] = np.eye(self.nf) * settings.disturbance_rate_std ** 2 * dm.dt
        R = np.diag(std ** 2)
        kf = KalmanFilter(dim_x=n, dim_z=ny, dim_u=nu)
        kf.F, kf.B, kf.H, kf.Q, kf.R = F, B, H, Q, R
        self.kf = kf
        self.nis = NisMonitor(ny, nis_window)
        self.reset()

    def reset(self) -> None:
        n = self.nx + self.nf
        s = self.settings
        self.kf.x = np.zeros((n, 1))
        P = np.zeros((n, n))
        P[:self.nx, :self.nx] = np.eye(self.nx) * s.initial_state_std ** 2
        P[self.nx:, self.nx:] = np.eye(self.nf) * s.initial_disturbance_std ** 2
        self.kf.P = P
        self.history.reset()
        self._u_prev = np.zeros(self.nu)
        self.steps = 0
        self._last_prior = None
        self.steady_since: int | None = None     # step at which the gain was frozen
        self._x = self.kf.x.reshape(-1).copy()

    @property
    def F(self) -> np.ndarray:
        return self.kf.F

    @property
    def H(self) -> np.ndarray:
        return self.kf.H

    @property
    def Q(self) -> np.ndarray:
        return self.kf.Q

    @property
    def R(self) -> np.ndarray:
        return self.kf.R

    @property
    def gain(self) -> np.ndarray:
        """The Kalman gain of the last update."""
        return self.kf.K

    def step(self, y: np.ndarray, u_prev: np.ndarray) -> Estimate:
        """One predict/update for measurement y_k given the inputs of the last interval.

        u_prev: u_{k−1} as computed (length n_inputs: the delayed entries are the values
        computed at k−1, which act at k−1+h). Returns the estimate at k.
        """
        u_prev = np.asarray(u_prev, dtype=float).reshape(self.nu)
        y = np.asarray(y, dtype=float).reshape(self.ny)
        ud = u_prev[self.idx_d]
        acting_d = ud if self.delay.h == 0 else self.history.applied()
        steady = self.steady_since is not None
        if self.steps > 0:
            if steady:
                self._x = self.kf.F @ self._x + self.kf.B @ u_prev
            else:
                self.kf.predict(u=u_prev.reshape(-1, 1))
        self.history.push(ud)
        pending = self.history.pending()
        S = self.delay.offset(pending)
        dm = self.dm
        known = (dm.D_u[:, self.idx_n] @ u_prev[self.idx_n]
                 + dm.D_u[:, self.idx_d] @ acting_d - dm.C @ S)
        if steady:
            innovation = y - known - self.kf.H @ self._x
            self._x = self._x + self._K @ innovation
            nis = self.nis.add(innovation, self._SI)
            X = self._x
        else:
            P_prior = self.kf.P
            self.kf.update((y - known).reshape(-1, 1))
            nis = self.nis.add(self.kf.y, self.kf.SI)
            X = self.kf.x.reshape(-1)
            self._maybe_freeze(P_prior)
        self.steps += 1
        z = X[:self.nx].copy()
        return Estimate(z - S, z, X[self.nx:].copy(), nis)

    def _maybe_freeze(self, P_prior: np.ndarray) -> None:
        """Freeze K and S once the prior covariance has stopped changing."""
        tol = self.settings.steady_state_tol
        last = getattr(self, '_last_prior', None)
        self._last_prior = P_prior.copy()
        if tol <= 0 or last is None:
            return
        # each entry against its own scale √(P_ii P_jj): the modal variances are many orders
        # below the disturbance's, and must have settled too
        d = np.sqrt(np.maximum(np.diag(P_prior), 0.0))
        scale = np.outer(d, d)
        if np.all(np.abs(P_prior - last) <= tol * scale):   # zero variance: unchanged
            self.steady_since = self.steps
            self._K = self.kf.K.copy()
            self._SI = self.kf.SI.copy()
            self._x = self.kf.x.reshape(-1).copy()

    @property
    def state(self) -> np.ndarray:
        """The current augmented state estimate X = [z; f]."""
        return self._x if self.steady_since is not None else self.kf.x.reshape(-1)
