"""Modal state-space model of the elastic links, built from a LinearModel ([DelayKF] §2.3).

The linearised plant M z̈ + D ż + K z = B w, z = [q; η], w = [τ; V] (joint torques, PZT
voltages), plus an unknown disturbance torque f at the joints (B_f = the torque columns of B),
is written in the modes of (K, M): z = Φ p, Φᵀ M Φ = I, Φᵀ K Φ = Ω².

Two treatments of the actuated joints:

``free`` ([DelayKF]: hub driven by a torque): the joints are free coordinates of the mode
problem; modes below `rigid_hz` are rigid-body modes. They are not states (their position is
not observable from strain/acceleration and PZTs cannot move them), but their acceleration
p̈_r = Φ_rᵀ B w is fed through to the accelerometer.

``clamped`` (velocity-controlled joints): the elastic modes with the joints clamped, driven
by the joint accelerations a = q̈ (a known input, taken from the joint velocities):
M_ee η̈ + D_ee η̇ + K_ee η = −M_ej a + B_eV V. No joint-torque disturbance acts here.

State x = [p; ṗ] of the first `n_modes` flexible modes, continuous form

    ẋ = A x + B_u u + B_f f,   y = C x + D_u u + D_f f

with u the known inputs (free: [τ; V]; clamped: [a; V]) and measurements y the selected
strain gauges [µε] then the selected accelerometer axes [m/s²] (small-signal, about the
linearisation point).
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from flexarm_nodes.estimation.errors import EstimationError, EstimatorConfigError
from flexarm_nodes.models.linear import LinearModel

JOINT_TREATMENTS = ('free', 'clamped')


@dataclass(frozen=True)
class ModalModel:
    """Continuous modal model (see module docstring for the equations).

    freqs_hz: (n_modes,) natural frequencies of the kept modes.
    mode_names: names of the modal coordinates ('mode1', ...).
    input_names: names of u; dist_names: names of f; output_names: names of y.
    A (2m, 2m), B_u (2m, nu), B_f (2m, nf), C (ny, 2m), D_u (ny, nu), D_f (ny, nf).
    shapes: (n, m) mode shapes in z (for reconstruction of physical deflections).
    """

    joints: str
    freqs_hz: np.ndarray
    mode_names: tuple[str, ...]
    input_names: tuple[str, ...]
    dist_names: tuple[str, ...]
    output_names: tuple[str, ...]
    A: np.ndarray
    B_u: np.ndarray
    B_f: np.ndarray
    C: np.ndarray
    D_u: np.ndarray
    D_f: np.ndarray
    shapes: np.ndarray

    @property
    def n_modes(self) -> int:
        return len(self.mode_names)

    @property
    def n_states(self) -> int:
        return 2 * self.n_modes


def _select_accel_rows(lm: LinearModel, axes: Sequence[int] | None) -> list[int]:
    if axes is not None:
        for a in axes:
            if a not in (0, 1, 2):
                raise EstimatorConfigError(f'accel axis {a!r}: expected 0 (x), 1 (y) or 2 (z)')
        return list(axes)
    acc = np.abs(lm.C_accel_acc).sum(axis=1) + np.abs(lm.C_accel_disp).sum(axis=1)
    if not np.any(acc > 0):
        return []
    return [i for i in range(3) if acc[i] > 1e-9 * acc.max()]


def modal_model(lm: LinearModel, *, joints: str = 'free', n_modes: int | None = None,
                use_strain: bool = True, use_accel: bool = True,
                gauges: Sequence[int] | None = None, accel_axes: Sequence[int] | None = None,
                rigid_hz: float = 0.2, static_correction: bool = True) -> ModalModel:
    """Build the modal model of `lm` (equations in the module docstring).

    n_modes: number of flexible modes kept (lowest first; None: all).
    gauges: indices of the strain gauges measured (None: all); accel_axes: accelerometer axes
    (None: those the model couples to). static_correction: add the truncated modes' static
    (residual-flexibility) strain Σ_t φ_t φ_tᵀ B w / ω_t² as feed-through, which matters
    for a gauge next to a PZT patch. Raises EstimatorConfigError for bad settings and
    EstimationError when no flexible mode or no measurement remains.
    """
    if joints not in JOINT_TREATMENTS:
        raise EstimatorConfigError(f'joints = {joints!r}: expected one of free, clamped')
    nj = lm.n_joints
    npzt = lm.B.shape[1] - nj
    if joints == 'free':
        Mz, Kz, Dz = lm.M, lm.K, lm.D
        w2, phi = scipy.linalg.eigh(Kz, Mz)
        flexible = np.sqrt(np.clip(w2, 0.0, None)) / (2 * np.pi) > rigid_hz
        phi_f, phi_r = phi[:, flexible], phi[:, ~flexible]
        Bw = lm.B                                    # w = [τ; V]
        shapes = phi_f
        input_names = tuple(f'joint{j + 1}_torque' for j in range(nj)) + tuple(
            lm.pzt_names or [f'pzt{i + 1}' for i in range(npzt)])
        dist_names = tuple(f'joint{j + 1}_disturbance' for j in range(nj))
        Bf_full = lm.B[:, :nj]
    else:
        M_ee, D_ee, K_ee, G, B_V = lm.joint_accel_form()
        w2, phi_e = scipy.linalg.eigh(K_ee, M_ee)
        flexible = np.ones(len(w2), dtype=bool)
        phi_f = phi_e
        phi_r = np.zeros((phi_e.shape[0], 0))
        Dz = D_ee
        Bw = np.hstack([G, B_V])                     # u = [a; V] on the elastic coordinates
        shapes = np.vstack([np.zeros((nj, phi_e.shape[1])), phi_e])
        input_names = tuple(f'joint{j + 1}_accel' for j in range(nj)) + tuple(
            lm.pzt_names or [f'pzt{i + 1}' for i in range(npzt)])
        dist_names = ()
        Bf_full = np.zeros((phi_e.shape[0], 0))
    w2f = w2[flexible]
    if w2f.size == 0:
        raise EstimationError('the model has no flexible mode above '
                              f'{rigid_hz:g} Hz to estimate')
    order = np.argsort(w2f)
    if n_modes is not None:
        if n_modes < 1:
            raise EstimatorConfigError(f'n_modes = {n_modes}: must be >= 1')
        order = order[:n_modes]
    dropped = np.setdiff1d(np.arange(w2f.size), order)
    # residual flexibility of the truncated modes (static correction of the strain outputs)
    phi_t = phi_f[:, dropped]
    resid = phi_t @ np.diag(1.0 / w2f[dropped]) @ phi_t.T if dropped.size else None
    if joints == 'clamped' and resid is not None:
        resid = np.block([[np.zeros((nj, nj)), np.zeros((nj, resid.shape[0]))],
                          [np.zeros((resid.shape[0], nj)), resid]])
    phi_f, w2f, shapes = phi_f[:, order], w2f[order], shapes[:, order]
    m = len(order)
    Omega2 = np.diag(w2f)
    Xi = phi_f.T @ Dz @ phi_f
    Bm = phi_f.T @ Bw                                # modal input of w / u
    Bmf = phi_f.T @ Bf_full
    A = np.block([[np.zeros((m, m)), np.eye(m)], [-Omega2, -Xi]])
    B_u = np.vstack([np.zeros_like(Bm), Bm])
    B_f = np.vstack([np.zeros_like(Bmf), Bmf])

    rows_C, rows_Du, rows_Df, names = [], [], [], []
    if use_strain and lm.C_strain.shape[0] > 0:
        idx = range(lm.C_strain.shape[0]) if gauges is None else gauges
        for g in idx:
            if not 0 <= g < lm.C_strain.shape[0]:
                raise EstimatorConfigError(
                    f'gauge index {g}: expected 0..{lm.C_strain.shape[0] - 1}')
            cs = lm.C_strain[g] @ shapes             # strain = C_strain z = C_strain Φ p
            rows_C.append(np.concatenate([cs, np.zeros(m)]))
            if static_correction and resid is not None:
                Bz = Bw if joints == 'free' else np.vstack([np.zeros((nj, Bw.shape[1])), Bw])
                Bfz = Bf_full if joints == 'free' else np.zeros((lm.n, 0))
                rows_Du.append(lm.C_strain[g] @ resid @ Bz)
                rows_Df.append(lm.C_strain[g] @ resid @ Bfz)
            else:
                rows_Du.append(np.zeros(Bm.shape[1]))
                rows_Df.append(np.zeros(Bmf.shape[1]))
            names.append(lm.gauge_names[g] if g < len(lm.gauge_names) else f'gauge{g + 1}')
    if use_accel:
        for ax in _select_accel_rows(lm, accel_axes):
            ca, cd = lm.C_accel_acc[ax], lm.C_accel_disp[ax]
            # z̈ = Φ_f p̈ (+ Φ_r Φ_rᵀ B w in free mode); p̈ = −Ω² p − Ξ ṗ + Bm u + Bmf f
            ca_m = ca @ shapes
            c_row = np.concatenate([cd @ shapes - ca_m @ Omega2, -ca_m @ Xi])
            du = ca_m @ Bm
            df = ca_m @ Bmf
            if joints == 'free' and phi_r.shape[1] > 0:
                rigid = ca @ phi_r @ phi_r.T
                du = du + rigid @ Bw
                df = df + rigid @ Bf_full
            if joints == 'clamped':
                du = du.copy()
                du[:nj] += ca[:nj]                   # the joint accelerations themselves
            rows_C.append(c_row)
            rows_Du.append(du)
            rows_Df.append(df)
            names.append('accel_' + 'xyz'[ax])
    if not rows_C:
        raise EstimationError('no measurement selected: enable strain and/or acceleration '
                              'on a robot that has those sensors')
    return ModalModel(joints, np.sqrt(w2f) / (2 * np.pi),
                      tuple(f'mode{i + 1}' for i in range(m)), input_names, dist_names,
                      tuple(names), A, B_u, B_f, np.array(rows_C), np.array(rows_Du),
                      np.array(rows_Df), shapes)


def modal_coordinates(model: ModalModel, M: np.ndarray, z: np.ndarray,
                      z_dot: np.ndarray) -> np.ndarray:
    """x = [p; ṗ] of the kept modes from a physical state (z, ż) of the same LinearModel:
    p = Φᵀ M z (Φᵀ M Φ = I; the rigid and the dropped modes are M-orthogonal to Φ).
    Free joints only (clamped shapes are normalised with M_ee, not M)."""
    if model.joints != 'free':
        raise EstimatorConfigError('modal_coordinates: only for joints = free')
    S = model.shapes
    z, z_dot = np.asarray(z, dtype=float), np.asarray(z_dot, dtype=float)
    if z.shape != (S.shape[0],) or z_dot.shape != (S.shape[0],):
        raise EstimatorConfigError(f'modal_coordinates: z {z.shape}, ż {z_dot.shape}: '
                                   f'expected ({S.shape[0]},) each')
    SM = S.T @ np.asarray(M, dtype=float)
    return np.concatenate([SM @ z, SM @ z_dot])


@dataclass(frozen=True)
class DiscreteModel:
    """ZOH discretisation of a ModalModel with sample time dt [s]:

        x_{k+1} = Φ x_k + Γ_u u_k + Γ_f f_k,   y_k = C x_k + D_u u_k + D_f f_k
    """

    dt: float
    Phi: np.ndarray
    Gamma_u: np.ndarray
    Gamma_f: np.ndarray
    C: np.ndarray
    D_u: np.ndarray
    D_f: np.ndarray
    model: ModalModel


def discretize(model: ModalModel, dt: float) -> DiscreteModel:
    """Exact zero-order-hold discretisation: [Φ Γ; 0 I] = expm([A B; 0 0]·dt)."""
    if not (dt > 0 and np.isfinite(dt)):
        raise EstimatorConfigError(f'dt = {dt!r}: must be a positive number of seconds')
    n = model.n_states
    Bw = np.hstack([model.B_u, model.B_f])
    nw = Bw.shape[1]
    big = np.zeros((n + nw, n + nw))
    big[:n, :n] = model.A
    big[:n, n:] = Bw
    E = scipy.linalg.expm(big * dt)
    Phi, Gam = E[:n, :n], E[:n, n:]
    nu = model.B_u.shape[1]
    return DiscreteModel(dt, Phi, Gam[:, :nu], Gam[:, nu:], model.C, model.D_u, model.D_f,
                         model)
