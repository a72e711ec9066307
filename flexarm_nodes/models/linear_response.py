"""Elastic response of a linear plant to a prescribed joint motion ([OptPZT] §3, eq. 4).

With the joints velocity-controlled (servo in speed mode tracking the reference), the
elastic coordinates obey the joint-acceleration form of the linear model

    M_ee η̈ + D_ee η̇ + K_ee η = G q̈(t),   G = −M_ej,

integrated exactly per step with the acceleration held at its mid-step value. The quintic
rest-to-rest motion is θ(s) = Δ (10 s³ − 15 s⁴ + 6 s⁵), s = t/T.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from flexarm_nodes.models.linear import LinearModel


def quintic(t: np.ndarray, distance: float, duration: float) -> tuple[np.ndarray, ...]:
    """Position, velocity, acceleration of the rest-to-rest quintic (0 outside [0, T])."""
    s = np.clip(np.asarray(t, dtype=float) / duration, 0.0, 1.0)
    inside = (np.asarray(t) >= 0) & (np.asarray(t) <= duration)
    pos = distance * (10 * s**3 - 15 * s**4 + 6 * s**5)
    vel = distance / duration * (30 * s**2 - 60 * s**3 + 30 * s**4) * inside
    acc = distance / duration**2 * (60 * s - 180 * s**2 + 120 * s**3) * inside
    return pos, vel, acc


def prescribed_response(lin: LinearModel, dt: float, qdd: np.ndarray) -> np.ndarray:
    """Elastic displacements η_k at t_k = k dt (k = 0..N) for joint accelerations qdd[k]
    held over [t_k, t_k+1) (shape (N, n_joints)). Returns (N + 1, n_elastic)."""
    M, D, K, G, _ = lin.joint_accel_form()
    n = M.shape[0]
    Minv = np.linalg.inv(M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K, -Minv @ D]])
    Bc = np.vstack([np.zeros((n, G.shape[1])), Minv @ G])
    nu = G.shape[1]
    E = scipy.linalg.expm(np.block([[A, Bc], [np.zeros((nu, 2 * n + nu))]]) * dt)
    Phi, Gam = E[:2 * n, :2 * n], E[:2 * n, 2 * n:]
    qdd = np.asarray(qdd, dtype=float).reshape(len(qdd), nu)
    out = np.zeros((len(qdd) + 1, n))
    x = np.zeros(2 * n)
    for k in range(len(qdd)):
        x = Phi @ x + Gam @ qdd[k]
        out[k + 1] = x[:n]
    return out


@dataclass(frozen=True)
class ResidualReport:
    """Strain at gauge 0 after a quintic move ([OptPZT] experiment 1)."""

    peak_during: float       # max |ε| during the move [µε]
    residual_peak: float     # max |ε| after the stop [µε]
    one_second_after: float  # max |ε| in [T + 1, T + 1.3] s [µε]
    settling_after_stop: float  # last time |ε| > threshold, minus T [s]
    threshold: float


def quintic_residual(lin: LinearModel, distance: float = np.pi / 2, duration: float = 0.5,
                     horizon: float = 20.0, dt: float = 2e-4, threshold: float = 1.0,
                     gauge: int = 0) -> ResidualReport:
    """Residual strain and settling time of the quintic move (prescribed joint motion)."""
    n_steps = int(round(horizon / dt))
    tm = (np.arange(n_steps) + 0.5) * dt
    qdd = np.zeros((n_steps, lin.n_joints))
    qdd[:, 0] = quintic(tm, distance, duration)[2]
    eta = prescribed_response(lin, dt, qdd)
    eps = eta @ lin.C_strain[gauge, lin.elastic]
    t = np.arange(n_steps + 1) * dt
    after = t >= duration
    over = np.nonzero(np.abs(eps) > threshold)[0]
    settle = (t[over[-1]] if len(over) else 0.0) - duration
    win = (t >= duration + 1.0) & (t <= duration + 1.3)
    return ResidualReport(float(np.abs(eps[~after]).max()), float(np.abs(eps[after]).max()),
                          float(np.abs(eps[win]).max()), float(settle), threshold)
