"""A closed-form hub + beam reference model and a Plant that integrates a LinearModel
exactly (zero-order hold). Test support only (closed-form unit tests under test/unit/control
and test/unit/estimation); real robots come from :func:`flexarm_nodes.models.registry.build_plant`.

hub_beam_model: one joint (hub inertia J_h) carrying a beam with m assumed modes of unit
modal mass, frequencies f_i, damping ζ, rigid-elastic coupling m_i, a PZT with modal
influence b_i, a root gauge c_i [µε per unit modal coordinate] and a tip accelerometer
(tangential axis y: a = L q̈ + Σ φ_i(L) η̈_i):

    [J   mᵀ] [q̈]   [0   0 ] [q̇]   [0  0 ] [q]   [1  0] [τ]
    [m   I ] [η̈] + [0  2ζΩ] [η̇] + [0  Ω²] [η] = [0  b] [V]
"""
from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import scipy.linalg

from flexarm_msgs_py.values import Wrench
from flexarm_nodes.models.linear import LinearModel
from flexarm_nodes.models.plant import Plant
from flexarm_nodes.models.sensors import ChannelSpec


def hub_beam_model(*, J: float = 0.05, freqs_hz: Sequence[float] = (3.9, 24.0),
                   zeta: float = 0.02, coupling: Sequence[float] = (0.08, 0.03),
                   pzt: Sequence[float] = (2e-4, -1.5e-4), gauge: Sequence[float] = (2e3, 1e3),
                   tip: Sequence[float] = (1.4, -1.2), length: float = 0.65) -> LinearModel:
    """The LinearModel of the module docstring."""
    w = 2 * np.pi * np.asarray(freqs_hz, dtype=float)
    m = w.size
    n = 1 + m
    M = np.eye(n)
    M[0, 0] = J + float(np.sum(np.square(coupling)))  # total inertia > coupled part
    M[0, 1:] = M[1:, 0] = coupling
    K = np.zeros((n, n))
    K[1:, 1:] = np.diag(w ** 2)
    D = np.zeros((n, n))
    D[1:, 1:] = np.diag(2 * zeta * w)
    B = np.zeros((n, 2))
    B[0, 0] = 1.0
    B[1:, 1] = pzt
    Cs = np.zeros((1, n))
    Cs[0, 1:] = gauge
    Ca = np.zeros((3, n))
    Ca[1, 0] = length
    Ca[1, 1:] = tip
    return LinearModel(np.zeros(1), 1, M, D, K, B, Cs, Ca, np.zeros((3, n)),
                       tuple(f'eta{i + 1}' for i in range(m)), ('root',), ('pzt',))


class LinearModelPlant(Plant):
    """Exact ZOH integration of M z̈ + D ż + K z = B [τ; V] + B_τ f_ext (f_ext: torque of
    the wrenches about the joint axis z, added to the joint torque)."""

    name = 'linear_reference'
    accel_frame = 'tip'

    def __init__(self, lm: LinearModel, torque_limit: float = np.inf,
                 voltage_limit: float = 150.0) -> None:
        super().__init__()
        self.lm = lm
        self.joint_names = tuple(f'joint{j + 1}' for j in range(lm.n_joints))
        self.gauge_names = lm.gauge_names
        self.pzt_names = lm.pzt_names
        self.link_names = ('link1',)
        self.torque_limit, self.voltage_limit = float(torque_limit), float(voltage_limit)
        nj = lm.n_joints
        self.torque_limits = np.full(nj, self.torque_limit)
        self.position_limits = np.tile([-np.inf, np.inf], (nj, 1))
        self.velocity_limits = np.full(nj, np.inf)
        self.gauge_channels = tuple(ChannelSpec(g) for g in lm.gauge_names)
        self.accel_channels = tuple(ChannelSpec(f'{self.accel_frame}_{a}') for a in 'xyz')
        self.internal_step = 5e-4
        self.n_report = lm.n - nj
        self._applied = np.zeros(nj)
        self._A, self._Bc = lm.state_space()
        self._cache: dict[float, tuple[np.ndarray, np.ndarray]] = {}
        self.reset()

    def reset(self, q0=None, dq0=None, *, static: bool = True) -> None:
        n, nj = self.lm.n, self.lm.n_joints
        self.x = np.zeros(2 * n)
        if q0 is not None:
            self.x[:nj] = q0
        if dq0 is not None:
            self.x[n:n + nj] = dq0
        self.t = 0.0
        self._u = np.zeros(self._Bc.shape[1])

    def set_elastic_state(self, displacement, velocity=None) -> None:
        n, nj = self.lm.n, self.lm.n_joints
        self.x[nj:n] = displacement
        if velocity is not None:
            self.x[n + nj:] = velocity

    def _disc(self, dt: float):
        if dt not in self._cache:
            nx, nu = self._Bc.shape
            big = np.zeros((nx + nu, nx + nu))
            big[:nx, :nx], big[:nx, nx:] = self._A, self._Bc
            E = scipy.linalg.expm(big * dt)
            self._cache[dt] = (E[:nx, :nx], E[:nx, nx:])
        return self._cache[dt]

    def step(self, dt, torque, pzt_voltage=None, wrenches: Sequence[Wrench] = ()) -> None:
        nj = self.lm.n_joints
        tau = np.clip(np.asarray(torque, dtype=float).reshape(nj), -self.torque_limit,
                      self.torque_limit)
        npzt = self._Bc.shape[1] - nj
        V = np.zeros(npzt) if pzt_voltage is None else np.clip(
            np.asarray(pzt_voltage, dtype=float).reshape(npzt), -self.voltage_limit,
            self.voltage_limit)
        ext = np.zeros(nj)
        for w in wrenches:
            ext[0] += float(w.torque[2])
        if not (np.all(np.isfinite(tau)) and np.all(np.isfinite(V))):
            raise ValueError('non-finite plant input')
        self._applied = tau
        self._u = np.concatenate([tau + ext, V])
        Ad, Bd = self._disc(float(dt))
        self.x = Ad @ self.x + Bd @ self._u
        self.t += dt

    def joint_positions(self):
        return self.x[:self.lm.n_joints].copy()

    def joint_velocities(self):
        n = self.lm.n
        return self.x[n:n + self.lm.n_joints].copy()

    def applied_torque(self):
        return self._applied.copy()

    def strain(self):
        return self.lm.C_strain @ self.x[:self.lm.n]

    def accelerations(self) -> np.ndarray:
        xd = self._A @ self.x + self._Bc @ self._u
        return xd[self.lm.n:]

    def tip_acceleration(self):
        n = self.lm.n
        return self.lm.C_accel_acc @ self.accelerations() + self.lm.C_accel_disp @ self.x[:n]

    def energy(self):
        n = self.lm.n
        z, zd = self.x[:n], self.x[n:]
        return 0.5 * zd @ self.lm.M @ zd + 0.5 * z @ self.lm.K @ z

    def arm_polylines(self, exaggeration: float = 1.0):
        return []

    def natural_frequencies(self, q=None):
        return self.lm.clamped_modes()[0]

    def linearize(self, q=None) -> LinearModel:
        return self.lm

    @property
    def elastic_names(self):
        return self.lm.elastic_names
