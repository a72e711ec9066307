"""Closed loop with a modal model of the elastic links: does the planner help damping?

[EAMPC] Fig. 5: a plane-1 disturbance decays faster when the planner raises the
controllability. This reproduces it in-process with the plant's linearisation:

- elastic dynamics, re-linearised at the measured q every planner period and reduced to the
  `modes` lowest clamped modes (mass-normalised Φ): ζ̈ + Φᵀ D Φ ζ̇ + Ω² ζ = Φᵀ G a, strain
  δ = C_ε Φ ζ (η = Φ ζ is carried across re-linearisations);
- joints track μ + ξ with a first-order velocity loop (time constant `tau_v`), a = q̈;
- vibration damping of eq. (1) on joint 1: ξ_1 = k_11 δ_1, with k_11 tuned at the
  start configuration turned to q2 = 0 (best controllability) for an added damping ratio
  `zeta_add` of the plane-1 mode, then fixed (as the paper's gains);
- disturbance at `disturb_at`: the plane-1 mode (largest gauge-1 strain) deflected so that
  gauge 1 reads `strain0` µε more ([EAMPC] §4.2 disturbs at the start).

Time is an argument: `inner_dt` integration step, the planner every settings.dt.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from flexarm_nodes.planning.mpc import MpcPlanner


def disturbance_response(planner: MpcPlanner, plant, q0, goal, duration: float,
                         strain0: float = 50.0, **kw) -> VibrationRun:
    """The disturbance's own response: run(strain0) − run(0) (same planner and goal).

    The modal model is linear in the elastic state for a given motion, and the motions of the
    two runs differ only by the small damping velocities, so the difference isolates the
    decay of the initial disturbance from the vibration the motion itself excites.
    """
    hit = run(planner, plant, q0, goal, duration, strain0=strain0, **kw)
    quiet = run(planner, plant, q0, goal, duration, strain0=0.0, k11=hit.k11,
                **{k: v for k, v in kw.items() if k != 'k11'})
    diff = hit.strain - quiet.strain
    settle, rms = _metrics(hit.t_fast, diff[:, 0], strain0, kw.get('disturb_at', 0.0))
    return VibrationRun(hit.t_fast, diff, hit.t, hit.q, hit.k11, settle, rms)


def _metrics(t: np.ndarray, delta: np.ndarray, strain0: float,
             t0: float = 0.0) -> tuple[float, float]:
    above = np.flatnonzero(np.abs(delta) >= 0.1 * abs(strain0)) if strain0 else np.array([])
    settle = float(t[above[-1]]) - t0 if above.size else 0.0
    return settle, float(np.sqrt(np.mean(delta ** 2)))


@dataclass
class VibrationRun:
    """t_fast (M,), strain (M, P) [µε]; t (n,), q (n, N) at planner ticks; k11; metrics."""

    t_fast: np.ndarray
    strain: np.ndarray
    t: np.ndarray
    q: np.ndarray
    k11: float
    settling_time: float      # last time |δ_1| ≥ 10 % of strain0, after the hit [s]
    rms: float                # RMS of δ_1 over the run [µε]


def _modal(lin, modes: int):
    M, D, K, G, _ = lin.joint_accel_form()
    w2, phi = scipy.linalg.eigh(K, M)
    phi = phi[:, :modes]
    C = lin.C_strain[:, lin.elastic]
    return M, phi, np.sqrt(np.clip(w2[:modes], 0, None)), phi.T @ D @ phi, phi.T @ G, C @ phi


def tune_k11(plant, q, zeta_add: float, modes: int = 2) -> float:
    """k_11 [(rad/s)/µε] adding `zeta_add` damping to mode 1 at q (quasi-ideal joint loop)."""
    _, _, w, _, B, Cm = _modal(plant.linearize(q), modes)
    m = int(np.argmax(np.abs(Cm[0])))        # the plane-1 mode (largest gauge-1 strain)
    bc = B[m, 0] * Cm[0, m]
    return float(-2.0 * w[m] * zeta_add / bc) if bc != 0 else 0.0


def run(planner: MpcPlanner, plant, q0, goal, duration: float, *, strain0: float = 50.0,
        zeta_add: float = 0.1, inner_dt: float = 0.002, tau_v: float = 0.01,
        modes: int = 2, k11: float | None = None, disturb_at: float = 0.0) -> VibrationRun:
    s = planner.settings
    q = np.asarray(q0, float).copy()
    v = np.zeros_like(q)
    if k11 is None:
        tune_q = q.copy()
        tune_q[1] = 0.0
        k11 = tune_k11(plant, tune_q, zeta_add, modes)
    M, phi, w, Dm, B, Cm = _modal(plant.linearize(q), modes)
    eta = np.zeros(phi.shape[0])
    eta_dot = np.zeros_like(eta)
    n_hit = int(round(disturb_at / s.dt))
    planner.reset()
    planner.set_goal(goal)
    sub = int(round(s.dt / inner_dt))
    ticks = int(round(duration / s.dt))
    t_fast, strain, t_slow, q_slow = [], [], [], []
    for n in range(ticks):
        M, phi, w, Dm, B, Cm = _modal(plant.linearize(q), modes)
        if n == n_hit and strain0:
            m1 = int(np.argmax(np.abs(Cm[0])))      # disturb the plane-1 mode
            eta = eta + phi[:, m1] * (strain0 / Cm[0, m1])
        z, z_dot = phi.T @ M @ eta, phi.T @ M @ eta_dot
        mu = planner.step(q).u0
        t_slow.append(n * s.dt)
        q_slow.append(q.copy())
        for m in range(sub):
            delta = Cm @ z
            xi = np.zeros_like(q)
            xi[0] = k11 * delta[0]
            a = (mu + xi - v) / tau_v
            z_ddot = B @ a - Dm @ z_dot - (w ** 2) * z
            z_dot = z_dot + inner_dt * z_ddot          # semi-implicit Euler
            z = z + inner_dt * z_dot
            v = v + inner_dt * a
            q = q + inner_dt * v
            t_fast.append(n * s.dt + (m + 1) * inner_dt)
            strain.append(Cm @ z)
        eta, eta_dot = phi @ z, phi @ z_dot
    t_fast, strain = np.array(t_fast), np.array(strain)
    settle, rms = _metrics(t_fast, strain[:, 0], strain0)
    return VibrationRun(t_fast, strain, np.array(t_slow), np.array(q_slow), k11, settle, rms)
