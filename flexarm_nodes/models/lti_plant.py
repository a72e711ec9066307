"""A single-link linear plant integrated exactly (matrix exponential, zero-order hold).

Shared by the assumed-mode (`piezo_link`) and finite-element (`fem_link`) models: both are
a rigid hub (angle θ about the vertical axis) carrying one elastic link that bends in the
horizontal plane, linear in z = [θ; η] (η: modal or nodal elastic coordinates):

    M z̈ + D ż + K z = B u + Q(wrenches),   u = [τ (joint torque after the gear); V (PZT)]

With x = [z; ż], ẋ = A x + B_c u + B_Q Q, and for a step dt with u, Q held constant
(zero-order hold) the exact update is

    x⁺ = Φ x + Γ_u u + Γ_Q Q,   [Φ Γ] = first block row of expm([[A, [B_c B_Q]], [0, 0]] dt),

cached per dt, so a step is one or two small mat-vecs. Several steps of the same dt and
inputs in a row (separate calls, or one call with `substeps=k`) are composed lazily
(P_k = [Φ^k, Σ Φ^i Γ_u] cached), so a node that substeps at 2 kHz between 500 Hz sensor
reads pays one mat-vec per read.

Outputs: strain = C_strain z [µε] (no static offset: gravity is normal to the bending plane);
tip accelerometer in its frame (x along the link, y transverse in the plane, z up):
specific force [−r_tip θ̇², a_y, +g] with a_y = c_acc · z̈ (transverse tip acceleration).
Disturbance wrenches (world frame) act on a named link at its attachment point: on 'hub'
only the vertical torque counts; on the elastic link the force is applied at the tip and its
component along the in-plane transverse direction e_t = (−sin θ, cos θ, 0) and the vertical
torque do work (out-of-plane and axial components are not modelled).
"""
from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import scipy.linalg

from flexarm_msgs_py.values import Wrench
from flexarm_nodes.errors import PlantInputError
from flexarm_nodes.models.kinematics import Chain, ChainJoint
from flexarm_nodes.models.linear import LinearModel
from flexarm_nodes.models.plant import Plant
from flexarm_nodes.models.sensors import ChannelSpec

_MAX_COMPOSE = 64


class _Disc:
    """Discrete matrices for one dt. full = [Φ, Γ_u, Γ_Q] acting on [x; u; Q];
    P[k] = [Φ^k, Σ_{i<k} Φ^i Γ_u] acting on [x; u] (k steps with the same u, no wrench)."""

    __slots__ = ('full', 'P')

    def __init__(self, full: np.ndarray, nu: int) -> None:
        self.full = full
        nx = full.shape[0]
        self.P: dict[int, np.ndarray] = {1: np.ascontiguousarray(full[:, :nx + nu])}

    def power(self, k: int) -> np.ndarray:
        """P[k] (k <= _MAX_COMPOSE), built incrementally: P[k] = Φ P[k−1] + [0, Γ_u]."""
        P = self.P.get(k)
        if P is None:
            P1 = self.P[1]
            nx = P1.shape[0]
            j = max(i for i in self.P if i < k)
            P = self.P[j]
            for i in range(j + 1, k + 1):
                P = P1[:, :nx] @ P
                P[:, nx:] += P1[:, nx:]
                self.P[i] = P
        return P


class LtiSingleLinkPlant(Plant):
    """Exactly discretised linear hub + elastic link plant (see module docstring).

    Parameters (all arrays over z = [θ; η], n = 1 + n_elastic):
      M, D, K: (n, n); B: (n, 1 + n_pzt); C_strain: (n_gauges, n) [µε per unit z];
      c_acc: (n,) transverse tip acceleration per unit z̈ [m/s² per unit];
      wrench_rows: link name -> (j_force (n,), j_torque (n,)): generalised force per newton
      of transverse tip force and per N·m of vertical torque;
      shape_x: (N,) points along the link from the clamp [m]; shape: (N, n) deflection
      w(shape_x) per unit z (zero hub column); hub_radius, tip_radius (axis → tip) [m];
      torque_limit [N·m], voltage_limit [V]; gravity [m/s²]; n_report: modes reported by
      natural_frequencies(); gauge_channels / accel_channels: sensor specs for SensorBank.
    """

    def __init__(self, *, name: str, M: np.ndarray, D: np.ndarray, K: np.ndarray,
                 B: np.ndarray, C_strain: np.ndarray, c_acc: np.ndarray,
                 wrench_rows: dict[str, tuple[np.ndarray, np.ndarray]],
                 shape_x: np.ndarray, shape: np.ndarray, hub_radius: float,
                 tip_radius: float, torque_limit: float, voltage_limit: float,
                 gravity: float, elastic_names: Sequence[str], gauge_names: Sequence[str],
                 pzt_names: Sequence[str], gauge_channels: Sequence[ChannelSpec],
                 accel_channels: Sequence[ChannelSpec], n_report: int,
                 joint_name: str = 'hub', link_name: str = 'link',
                 accel_frame: str = 'tip_accel') -> None:
        super().__init__()
        self.name = name
        self.joint_names = (joint_name,)
        self.gauge_names = tuple(gauge_names)
        self.pzt_names = tuple(pzt_names)
        self.link_names = tuple(wrench_rows)
        self.accel_frame = accel_frame
        self.link_name = link_name
        self.gauge_channels = tuple(gauge_channels)
        self.accel_channels = tuple(accel_channels)
        self._elastic_names = tuple(elastic_names)
        self.M, self.D, self.K, self.B = (np.asarray(a, dtype=float) for a in (M, D, K, B))
        self.C_strain = np.asarray(C_strain, dtype=float)
        self.c_acc = np.asarray(c_acc, dtype=float)
        self.wrench_rows = {k: (np.asarray(a, float), np.asarray(b, float))
                            for k, (a, b) in wrench_rows.items()}
        self.shape_x = np.asarray(shape_x, dtype=float)
        self.shape = np.asarray(shape, dtype=float)
        self.hub_radius, self.tip_radius = float(hub_radius), float(tip_radius)
        self.torque_limit, self.voltage_limit = float(torque_limit), float(voltage_limit)
        self.gravity = float(gravity)
        self.n_report = int(n_report)
        n = self.M.shape[0]
        self.n = n
        self.nu = self.B.shape[1]
        Minv = np.linalg.inv(self.M)
        self.A = np.block([[np.zeros((n, n)), np.eye(n)],
                           [-Minv @ self.K, -Minv @ self.D]])
        self.Bc = np.vstack([np.zeros((n, self.nu)), Minv @ self.B])
        self.BQ = np.vstack([np.zeros((n, n)), Minv])
        # transverse tip acceleration a_y = ra·x + rb·u + rq·Q
        self._ra = self.c_acc @ self.A[n:]
        self._rb = self.c_acc @ self.Bc[n:]
        self._rq = self.c_acc @ self.BQ[n:]
        self._disc: dict[float, _Disc] = {}
        nx = 2 * n
        # one buffer [x; u; Q]: views _x, _u, _Q are updated in place
        self._xu = np.zeros(nx + self.nu + n)
        self._x = self._xu[:nx]
        self._u = self._xu[nx:nx + self.nu]
        self._Q = self._xu[nx + self.nu:]
        self._xs = self._xu[:nx + self.nu]
        self._z = self._xu[:n]
        self._r_acc = np.concatenate([self._ra, self._rb, self._rq])
        self._buf = np.zeros(nx)
        self._tau = 0.0
        self._v = 0.0
        self._q_active = False
        self._pending_dt = 0.0
        self._pending_k = 0
        self._cur: _Disc | None = None
        self.reset()

    # ------------------------------------------------------------ discretisation
    def _discretise(self, dt: float) -> _Disc:
        nx, nu, n = 2 * self.n, self.nu, self.n
        big = np.zeros((nx + nu + n, nx + nu + n))
        big[:nx, :nx] = self.A
        big[:nx, nx:nx + nu] = self.Bc
        big[:nx, nx + nu:] = self.BQ
        E = scipy.linalg.expm(big * dt)
        d = _Disc(np.ascontiguousarray(E[:nx, :]), nu)
        if len(self._disc) > 64:
            self._disc.clear()
        self._disc[dt] = d
        return d

    def discrete(self, dt: float) -> tuple[np.ndarray, np.ndarray]:
        """(Φ, Γ_u) of the exact zero-order-hold discretisation for step dt [s]."""
        d = self._disc.get(dt) or self._discretise(dt)
        nx = 2 * self.n
        return d.full[:, :nx].copy(), d.full[:, nx:nx + self.nu].copy()

    def _flush(self) -> None:
        k = self._pending_k
        if k:
            d = self._cur
            while k > _MAX_COMPOSE:
                np.dot(d.power(_MAX_COMPOSE), self._xs, out=self._buf)
                self._x[:] = self._buf
                k -= _MAX_COMPOSE
            P = d.P.get(k)
            np.dot(d.power(k) if P is None else P, self._xs, out=self._buf)
            self._x[:] = self._buf
            self._pending_k = 0

    # ------------------------------------------------------------ state
    def reset(self, q0: Sequence[float] | None = None, dq0: Sequence[float] | None = None,
              *, static: bool = True) -> None:
        self._pending_k = 0
        self._xu[:] = 0.0
        self._tau = self._v = 0.0
        self._q_active = False
        if q0 is not None:
            self._x[0] = self._scalar('q0', q0)
        if dq0 is not None:
            self._x[self.n] = self._scalar('dq0', dq0)
        self.t = 0.0

    def set_elastic_state(self, displacement: Sequence[float],
                          velocity: Sequence[float] | None = None) -> None:
        self._flush()
        m = self.n - 1
        d = np.asarray(displacement, dtype=float).ravel()
        if d.shape != (m,) or not np.all(np.isfinite(d)):
            raise PlantInputError(f'{self.name}: elastic displacement {d.tolist()}: expected '
                                  f'{m} finite values ({", ".join(self._elastic_names)})')
        self._x[1:self.n] = d
        if velocity is not None:
            v = np.asarray(velocity, dtype=float).ravel()
            if v.shape != (m,) or not np.all(np.isfinite(v)):
                raise PlantInputError(f'{self.name}: elastic velocity {v.tolist()}: expected '
                                      f'{m} finite values')
            self._x[self.n + 1:] = v

    def state(self) -> np.ndarray:
        """Copy of x = [z; ż]."""
        self._flush()
        return self._x.copy()

    @staticmethod
    def _scalar(what: str, v) -> float:
        a = np.asarray(v, dtype=float).ravel()
        if a.shape != (1,) or not math.isfinite(a[0]):
            raise PlantInputError(f'{what} = {np.asarray(v).tolist()}: expected one finite '
                                  f'value (single joint)')
        return float(a[0])

    def step(self, dt: float, torque: np.ndarray, pzt_voltage: np.ndarray | None = None,
             wrenches: Sequence[Wrench] = (), substeps: int = 1) -> None:
        """Advance `substeps` steps of dt holding the inputs: x ← Φ(dt) x + Γ_u(dt) u
        (+ Γ_Q Q for wrenches); τ and V are clipped at their limits.
        Raises PlantInputError (state unchanged) for non-finite or mis-sized inputs."""
        try:
            tau = float(torque[0]) if len(torque) == 1 else math.nan
        except TypeError:
            tau = float(torque)
        if not math.isfinite(tau):
            raise PlantInputError(f'{self.name}: torque = {np.asarray(torque).tolist()}: '
                                  f'expected one finite value [N·m]')
        lim = self.torque_limit
        tau = lim if tau > lim else (-lim if tau < -lim else tau)
        v = 0.0
        if pzt_voltage is not None and self.nu > 1:
            if len(pzt_voltage) != 1:
                raise PlantInputError(f'{self.name}: pzt_voltage = '
                                      f'{np.asarray(pzt_voltage).tolist()}: expected 1 value [V]')
            v = float(pzt_voltage[0])
            if not math.isfinite(v):
                raise PlantInputError(f'{self.name}: pzt_voltage = {v}: must be finite [V]')
            vl = self.voltage_limit
            v = vl if v > vl else (-vl if v < -vl else v)
        elif pzt_voltage is not None and len(pzt_voltage):
            raise PlantInputError(f'{self.name}: pzt_voltage = '
                                  f'{np.asarray(pzt_voltage).tolist()}: this robot has no PZT')
        if substeps != 1 and (not isinstance(substeps, int) or substeps < 1):
            raise PlantInputError(f'{self.name}: substeps = {substeps!r}: expected an integer '
                                  f'>= 1')
        if (wrenches or self._q_active or dt != self._pending_dt or tau != self._tau
                or v != self._v):
            self._new_inputs(dt, tau, v, wrenches, substeps)
        else:
            self._pending_k += substeps
        self.t += dt * substeps

    def step_n(self, dt: float, n: int, torque: np.ndarray,
               pzt_voltage: np.ndarray | None = None, wrenches: Sequence[Wrench] = ()) -> None:
        """n steps of dt with held inputs, composed exactly (= `step(..., substeps=n)`)."""
        self.step(dt, torque, pzt_voltage, wrenches, int(n))

    def _new_inputs(self, dt: float, tau: float, v: float, wrenches: Sequence[Wrench],
                    substeps: int) -> None:
        if not (dt > 0.0 and math.isfinite(dt)):
            raise PlantInputError(f'{self.name}: dt = {dt}: must be finite and > 0 [s]')
        Q = self.generalized_forces(wrenches) if wrenches else None   # flushes; may raise
        self._flush()
        d = self._disc.get(dt) or self._discretise(dt)
        self._cur, self._pending_dt = d, dt
        self._tau, self._v = tau, v
        self._u[0] = tau
        if self.nu > 1:
            self._u[1] = v
        if Q is not None:      # wrench steps are applied at once with the full matrix
            self._Q[:] = Q
            self._q_active = True
            for _ in range(substeps):
                np.dot(d.full, self._xu, out=self._buf)
                self._x[:] = self._buf
            return
        if self._q_active:
            self._Q[:] = 0.0
            self._q_active = False
        self._pending_k = substeps

    def generalized_forces(self, wrenches: Sequence[Wrench]) -> np.ndarray:
        """Q over z for world-frame wrenches (module docstring). Raises PlantInputError."""
        self._flush()
        Q = np.zeros(self.n)
        th = self._x[0]
        et = np.array([-math.sin(th), math.cos(th), 0.0])
        for w in wrenches:
            rows = self.wrench_rows.get(w.link)
            if rows is None:
                raise PlantInputError(f'{self.name}: wrench on unknown link {w.link!r}; links: '
                                      f'{", ".join(self.link_names)}')
            f = np.asarray(w.force, dtype=float)
            tq = np.asarray(w.torque, dtype=float)
            if f.shape != (3,) or tq.shape != (3,) or not (np.all(np.isfinite(f))
                                                           and np.all(np.isfinite(tq))):
                raise PlantInputError(f'{self.name}: wrench on {w.link!r}: force {f.tolist()}, '
                                      f'torque {tq.tolist()}: expected 3 finite values each')
            Q += rows[0] * float(f @ et) + rows[1] * float(tq[2])
        return Q

    # ------------------------------------------------------------ outputs
    def joint_positions(self) -> np.ndarray:
        self._flush()
        return self._x[:1].copy()

    def joint_velocities(self) -> np.ndarray:
        self._flush()
        return self._x[self.n:self.n + 1].copy()

    def applied_torque(self) -> np.ndarray:
        return np.array([self._tau])

    def applied_voltage(self) -> np.ndarray:
        """PZT voltages applied during the last step (after limits) [V]."""
        return self._u[1:].copy()

    def strain(self) -> np.ndarray:
        self._flush()
        return np.dot(self.C_strain, self._z)

    def tip_acceleration(self) -> np.ndarray:
        if not self.accel_frame:
            return np.zeros(3)
        self._flush()
        x = self._x
        ay = float(np.dot(self._r_acc, self._xu))
        w = x[self.n]
        return np.array([-self.tip_radius * w * w, ay, self.gravity])

    def energy(self) -> float:
        self._flush()
        z, v = self._x[:self.n], self._x[self.n:]
        return 0.5 * float(v @ self.M @ v) + 0.5 * float(z @ self.K @ z)

    def arm_polylines(self, exaggeration: float = 1.0) -> list[np.ndarray]:
        self._flush()
        th = self._x[0]
        w = self.shape @ self._x[:self.n] * exaggeration
        xl = np.concatenate([[0.0], self.hub_radius + self.shape_x])
        yl = np.concatenate([[0.0], w])
        c, s = math.cos(th), math.sin(th)
        return [np.column_stack([c * xl - s * yl, s * xl + c * yl, np.zeros_like(xl)])]

    def natural_frequencies(self, q: Sequence[float] | None = None) -> np.ndarray:
        """First n_report clamped-hub natural frequencies [Hz] (configuration-independent)."""
        return self.linearize(q).clamped_modes()[0][:self.n_report]

    def linearize(self, q: Sequence[float] | None = None) -> LinearModel:
        """The model itself (it is linear and configuration-independent); q is recorded."""
        qq = self.joint_positions() if q is None else np.array([self._scalar('q', q)])
        acc = np.zeros((3, self.n))
        acc[1] = self.c_acc
        return LinearModel(q=qq, n_joints=1, M=self.M.copy(), D=self.D.copy(),
                           K=self.K.copy(), B=self.B.copy(), C_strain=self.C_strain.copy(),
                           C_accel_acc=acc, C_accel_disp=np.zeros((3, self.n)),
                           elastic_names=self._elastic_names, gauge_names=self.gauge_names,
                           pzt_names=self.pzt_names)

    def kinematics(self) -> Chain:
        return Chain(joints=(
            ChainJoint(self.joint_names[0], 'actuated', (0.0, 0.0, 0.0), (0.0, 0.0, 0.0),
                       (0.0, 0.0, 1.0)),
            ChainJoint(f'{self.link_name}_plane', 'elastic', (self.hub_radius, 0.0, 0.0),
                       (0.0, 0.0, 0.0), (0.0, 0.0, 1.0))),
            tip_xyz=(self.tip_radius - self.hub_radius, 0.0, 0.0))

    @property
    def elastic_names(self) -> tuple[str, ...]:
        return self._elastic_names

    #: visual cross-section of the link for urdf() [m] (width, thickness); builders set it
    visual_section: tuple[float, float] = (0.03, 0.003)
    #: the link as uniform segments (length [m], EI [N·m²], ρA [kg/m]) from the clamp, and
    #: its tip body (mass [kg], rotary inertia [kg·m²]), for the closed-form check
    segments: tuple[tuple[float, float, float], ...] = ()
    tip_body: tuple[float, float] = (0.0, 0.0)

    def closed_form_frequencies(self, n: int | None = None) -> np.ndarray:
        """Hub-clamped natural frequencies [Hz] of the same (stepped) Euler–Bernoulli
        cantilever from the exact transfer-matrix characteristic equation
        (:func:`flexarm_nodes.models.beam.stepped_natural_frequencies`)."""
        from flexarm_nodes.models import beam

        return beam.stepped_natural_frequencies(n or self.n_report, self.segments,
                                                *self.tip_body)

    def urdf(self) -> str:
        """URDF of the undeformed arm: base_link → continuous hub joint (z) → hub link → link
        (a box L × b × t from the clamp), and the accelerometer frame at the tip."""
        L = self.tip_radius - self.hub_radius
        b, t = self.visual_section
        j, ln = self.joint_names[0], self.link_name
        acc = ''
        if self.accel_frame:
            acc = (f'  <link name="{self.accel_frame}"/>\n'
                   f'  <joint name="{self.accel_frame}_mount" type="fixed">\n'
                   f'    <parent link="{ln}"/><child link="{self.accel_frame}"/>\n'
                   f'    <origin xyz="{L:.6g} 0 0" rpy="0 0 0"/>\n  </joint>\n')
        return (f'<?xml version="1.0"?>\n<robot name="{self.name}">\n'
                f'  <link name="base_link"/>\n'
                f'  <link name="{j}_link">\n    <visual><geometry><cylinder radius='
                f'"{max(self.hub_radius, 0.01):.6g}" length="0.02"/></geometry></visual>\n'
                f'  </link>\n'
                f'  <joint name="{j}" type="continuous">\n'
                f'    <parent link="base_link"/><child link="{j}_link"/>\n'
                f'    <axis xyz="0 0 1"/>\n  </joint>\n'
                f'  <link name="{ln}">\n    <visual>\n'
                f'      <origin xyz="{L / 2:.6g} 0 0" rpy="0 0 0"/>\n'
                f'      <geometry><box size="{L:.6g} {t:.6g} {b:.6g}"/></geometry>\n'
                f'    </visual>\n  </link>\n'
                f'  <joint name="{ln}_clamp" type="fixed">\n'
                f'    <parent link="{j}_link"/><child link="{ln}"/>\n'
                f'    <origin xyz="{self.hub_radius:.6g} 0 0" rpy="0 0 0"/>\n  </joint>\n'
                f'{acc}</robot>\n')
