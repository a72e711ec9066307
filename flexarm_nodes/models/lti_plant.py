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

Physical limits (:mod:`flexarm_nodes.models.physical_limits`): the hub's hard stops and the
motor's torque–speed line are nonlinear inputs added to the joint torque u[0]. They are
evaluated once per internal step and held over it (the motor torque from the state at the
start of the step; the stop torque as the mean of its values at the start and at the end
predicted with the exact linear update, a predictor–corrector), while the linear part keeps
its exact discretisation. Steps on which no limit acts (start and end inside the stops, the
command below the torque–speed line) are composed exactly as before, so a run that never
touches a limit is bit-for-bit the run without limits; the check is made lazily at the next
read, over every pending step, from the cached powers Φ^i. A step of dt longer than
`internal_step` that needs the limits is split into equal sub-steps no longer than
`internal_step`, so the contact is resolved at the internal rate whatever dt the caller
uses. The stop stiffness of the robot files keeps the contact frequency √(k/J_c)/2π well
below the Nyquist rate of the internal step (lti_fields.check_contact).
"""
from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import scipy.linalg

from flexarm_msgs_py.values import FrameTransform, Wrench
from flexarm_nodes.errors import ModelError, PlantInputError
from flexarm_nodes.models.kinematics import Chain, ChainJoint, axis_angle, frame_transform
from flexarm_nodes.models.linear import LinearModel
from flexarm_nodes.models.physical_limits import (
    PhysicalLimits,
    motor_torque_scalar,
    stop_energy,
    stop_torque,
    stop_torque_scalar,
)
from flexarm_nodes.models.plant import Capability, Plant
from flexarm_nodes.models.sensors import ChannelSpec

_MAX_COMPOSE = 64
#: the step [s] at which the limits are evaluated at most: the 2 kHz minimum internal rate
#: of plant_sim (sim/config.py), for which the robot files' stop stiffness is chosen
LTI_INTERNAL_STEP = 5e-4


class _Disc:
    """Discrete matrices for one dt. full = [Φ, Γ_u, Γ_Q] acting on [x; u; Q];
    P[k] = [Φ^k, Σ_{i<k} Φ^i Γ_u] acting on [x; u] (k steps with the same u, no wrench)."""

    __slots__ = ('full', 'P', 'R', '_rows')

    def __init__(self, full: np.ndarray, nu: int) -> None:
        self.full = full
        nx = full.shape[0]
        self.P: dict[int, np.ndarray] = {1: np.ascontiguousarray(full[:, :nx + nu])}
        self.R: np.ndarray | None = None
        self._rows: dict[int, np.ndarray] = {}

    def rows(self, n: int, c: int) -> np.ndarray:
        """joint_rows(n)[:2 (c + 1)], contiguous and cached (θ, θ̇ before steps 0..c)."""
        r = self._rows.get(c)
        if r is None:
            r = self._rows[c] = np.ascontiguousarray(self.joint_rows(n)[:2 * (c + 1)])
        return r

    def joint_rows(self, n: int) -> np.ndarray:
        """R with rows (θ, θ̇) of P[i] for i = 0.._MAX_COMPOSE (P[0] = [I, 0]), interleaved:
        R[2i] @ [x; u] = θ before step i, R[2i + 1] @ [x; u] = θ̇ before step i."""
        if self.R is None:
            P1 = self.P[1]
            nx, w = P1.shape
            R = np.zeros((2 * (_MAX_COMPOSE + 1), w))
            R[0, 0] = 1.0
            R[1, n] = 1.0
            self.power(_MAX_COMPOSE)
            for i in range(1, _MAX_COMPOSE + 1):
                R[2 * i] = self.P[i][0]
                R[2 * i + 1] = self.P[i][n]
            self.R = R
        return self.R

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
      natural_frequencies(); gauge_channels / accel_channels: sensor specs for SensorBank;
      limits: the hub's PhysicalLimits (default: torque_limit only; its torque_limit must
      equal torque_limit); internal_step: the longest step [s] at which the limits are
      evaluated (module docstring).
    """

    capabilities = frozenset({Capability.CLOSED_FORM_FREQUENCIES, Capability.LINEAR_STATE,
                              Capability.ELASTIC_REST})
    closed_form_note = 'Euler-Bernoulli stepped cantilever (exact transfer matrices)'

    def __init__(self, *, name: str, M: np.ndarray, D: np.ndarray, K: np.ndarray,
                 B: np.ndarray, C_strain: np.ndarray, c_acc: np.ndarray,
                 wrench_rows: dict[str, tuple[np.ndarray, np.ndarray]],
                 shape_x: np.ndarray, shape: np.ndarray, hub_radius: float,
                 tip_radius: float, torque_limit: float, voltage_limit: float,
                 gravity: float, elastic_names: Sequence[str], gauge_names: Sequence[str],
                 pzt_names: Sequence[str], gauge_channels: Sequence[ChannelSpec],
                 accel_channels: Sequence[ChannelSpec], n_report: int,
                 joint_name: str = 'hub', link_name: str = 'link',
                 accel_frame: str = 'tip_accel', limits: PhysicalLimits | None = None,
                 internal_step: float = LTI_INTERNAL_STEP) -> None:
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
        if limits is None:
            limits = PhysicalLimits.build(1, torque_limit=self.torque_limit)
        if limits.n_joints != 1 or float(limits.torque_limit[0]) != self.torque_limit:
            raise ModelError(f'{name}: limits for {limits.n_joints} joints with torque_limit '
                             f'{limits.torque_limit.tolist()}: expected 1 joint with '
                             f'torque_limit {self.torque_limit:g} N·m')
        if not (internal_step > 0 and math.isfinite(internal_step)):
            raise ModelError(f'{name}: internal_step = {internal_step!r}: expected a finite '
                             f'value > 0 [s]')
        self._limits = limits
        self._lim1 = tuple(float(a[0]) for a in (
            limits.position_min, limits.position_max, limits.stop_stiffness,
            limits.stop_damping, limits.no_load_speed, limits.torque_limit))
        self.internal_step = float(internal_step)
        self.torque_limits = limits.torque_limit.copy()
        self.position_limits = np.array([[limits.position_min[0], limits.position_max[0]]])
        self.velocity_limits = limits.no_load_speed.copy()
        self._limited = limits.has_stops or limits.has_speed_limit
        self._applied = 0.0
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
            self._pending_k = 0
            if self._limited:
                self._flush_limited(k)
                return
            d = self._cur
            while k > _MAX_COMPOSE:
                np.dot(d.power(_MAX_COMPOSE), self._xs, out=self._buf)
                self._x[:] = self._buf
                k -= _MAX_COMPOSE
            P = d.P.get(k)
            np.dot(d.power(k) if P is None else P, self._xs, out=self._buf)
            self._x[:] = self._buf

    # ------------------------------------------------------------ physical limits
    def _first_limited(self, qw: list[float]) -> int:
        """Index of the first step on which a limit acts, -1 if none, from the interleaved
        states qw = [θ_0, θ̇_0, …, θ_c, θ̇_c]: a limit acts on step i if θ_i or θ_{i+1} is
        beyond a stop, or the held command is cut by the torque–speed line at θ̇_i
        (sign(τ) θ̇_i > ω_0 (1 − |τ| / τ_max)). Plain floats: the lists are tiny."""
        lo, hi, _k, _d, w0, tmax = self._lim1
        tau = self._tau
        speed = tau != 0.0 and w0 != math.inf
        thr = w0 * (1.0 - abs(tau) / tmax) if speed else 0.0
        q, w = qw[0::2], qw[1:-1:2]
        if lo <= min(q) and max(q) <= hi and not (
                speed and (max(w) if tau > 0.0 else -min(w)) > thr):
            return -1                                   # the common case: all free
        sgn = 1.0 if tau > 0.0 else -1.0
        for i in range(len(w)):
            if not lo <= q[i] <= hi or not lo <= q[i + 1] <= hi:
                return i
            if speed and w[i] * sgn > thr:
                return i
        return -1

    def _flush_limited(self, k: int) -> None:
        """k pending steps with the held command: composed exactly while no limit acts on
        any of them, stepped with the limits from the first step one acts on."""
        d = self._cur
        n = self.n
        while k:
            c = min(k, _MAX_COMPOSE)
            self._u[0] = self._tau
            j = self._first_limited(np.dot(d.rows(n, c), self._xs).tolist())
            if j < 0:
                P = d.P.get(c)
                np.dot(d.power(c) if P is None else P, self._xs, out=self._buf)
                self._x[:] = self._buf
                self._applied = self._tau
                k -= c
                continue
            if j:
                np.dot(d.power(j), self._xs, out=self._buf)
                self._x[:] = self._buf
            for _ in range(c - j):
                self._limited_step(self._pending_dt)
            k -= c

    def _limited_step(self, dt: float) -> None:
        """One step of dt (split into sub-steps <= internal_step) with the limits held over
        each sub-step: the motor torque from the torque–speed line at its start, the stop
        torque the mean of its start value and its value at the end predicted with the
        exact update (predictor–corrector: the spring–damper contact then neither gains
        nor loses energy to first order in the step, where a start-of-step value would add
        energy every bounce). [x; u; Q] as set by the caller; u[0] is left at the total joint
        torque of the last sub-step (tip_acceleration() sees it), composing resets it."""
        m = max(1, math.ceil(dt / self.internal_step - 1e-9))
        h = dt / m
        d = self._disc.get(h) or self._discretise(h)
        lo, hi, k, dmp, w0, tmax = self._lim1
        n, x, u, buf = self.n, self._x, self._u, self._buf
        full, xu = (d.full, self._xu) if self._q_active else (d.P[1], self._xs)
        tau = self._tau
        for _ in range(m):
            tm = motor_torque_scalar(tau, float(x[n]), tmax, w0)
            s0 = stop_torque_scalar(float(x[0]), float(x[n]), lo, hi, k, dmp)
            u[0] = tm + s0
            np.dot(full, xu, out=buf)
            s1 = stop_torque_scalar(float(buf[0]), float(buf[n]), lo, hi, k, dmp)
            if s0 != s1:
                u[0] = tm + 0.5 * (s0 + s1)
                np.dot(full, xu, out=buf)
            x[:] = buf
            self._applied = tm

    @property
    def physical_limits(self) -> PhysicalLimits:
        """The hub's hard stops, torque–speed line and torque limit (robot file)."""
        return self._limits

    # ------------------------------------------------------------ state
    def reset(self, q0: Sequence[float] | None = None, dq0: Sequence[float] | None = None,
              *, static: bool = True) -> None:
        self._pending_k = 0
        self._xu[:] = 0.0
        self._tau = self._v = 0.0
        self._applied = 0.0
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
        self._applied = tau
        if Q is not None:      # wrench steps are applied at once with the full matrix
            self._Q[:] = Q
            self._q_active = True
            if self._limited:
                n = self.n
                for _ in range(substeps):
                    self._u[0] = tau
                    np.dot(d.full, self._xu, out=self._buf)
                    x, b = self._x, self._buf
                    if self._first_limited([x[0], x[n], b[0], b[n]]) < 0:
                        x[:] = b
                        self._applied = tau
                    else:
                        self._limited_step(dt)
                return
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
        """Motor torque of the last step after the torque limit and torque–speed line
        [N·m] (the stop's contact torque is not a motor torque and is not included)."""
        if self._limited:
            self._flush()
            return np.array([self._applied])
        return np.array([self._tau])

    def stop_torque(self) -> np.ndarray:
        """Contact torque of the hub's stops at the current state [N·m] (0 inside)."""
        self._flush()
        return stop_torque(self._x[:1], self._x[self.n:self.n + 1], self._limits)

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
        e = 0.5 * float(v @ self.M @ v) + 0.5 * float(z @ self.K @ z)
        return e + stop_energy(z[:1], self._limits) if self._limited else e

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

    def elastic_rest(self, q: Sequence[float] | None = None) -> np.ndarray:
        """Zeros: gravity is normal to the bending plane, so the link rests undeformed."""
        return np.zeros(self.n - 1)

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

    def link_frames(self) -> list[FrameTransform]:
        """The hub (θ about z) and the deflected tip '<link>_tip' on the link: at
        (x_N, w(x_N), 0) from the clamp, turned by the end slope atan(Δw/Δx) of the last two
        shape points (a frame beyond the URDF: the modal deflection has no URDF joint)."""
        self._flush()
        th = float(self._x[0])
        w = self.shape @ self._x[:self.n]
        xs = self.shape_x
        slope = math.atan2(w[-1] - w[-2], xs[-1] - xs[-2]) if xs.size > 1 else 0.0
        j, ln = self.joint_names[0], self.link_name
        return [frame_transform('base_link', f'{j}_link', axis_angle((0, 0, 1), th),
                                (0.0, 0.0, 0.0)),
                frame_transform(ln, f'{ln}_tip', axis_angle((0, 0, 1), slope),
                                (xs[-1], w[-1], 0.0))]

    def fixed_frames(self) -> list[FrameTransform]:
        """The link at the clamp and the accelerometer frame (urdf())."""
        j, ln = self.joint_names[0], self.link_name
        out = [frame_transform(f'{j}_link', ln, np.eye(3), (self.hub_radius, 0.0, 0.0))]
        if self.accel_frame:
            out.append(frame_transform(ln, self.accel_frame, np.eye(3),
                                       (self.tip_radius - self.hub_radius, 0.0, 0.0)))
        return out

    def urdf(self) -> str:
        """URDF of the undeformed arm: base_link → continuous hub joint (z) → hub link → link
        (a box L × b × t from the clamp), and the accelerometer frame at the tip; collision
        shapes = the visual ones."""
        L = self.tip_radius - self.hub_radius
        b, t = self.visual_section
        hub = (f'<geometry><cylinder radius="{max(self.hub_radius, 0.01):.6g}" '
               f'length="0.02"/></geometry>')
        strip = (f'<origin xyz="{L / 2:.6g} 0 0" rpy="0 0 0"/>'
                 f'<geometry><box size="{L:.6g} {t:.6g} {b:.6g}"/></geometry>')
        j, ln = self.joint_names[0], self.link_name
        acc = ''
        if self.accel_frame:
            acc = (f'  <link name="{self.accel_frame}"/>\n'
                   f'  <joint name="{self.accel_frame}_mount" type="fixed">\n'
                   f'    <parent link="{ln}"/><child link="{self.accel_frame}"/>\n'
                   f'    <origin xyz="{L:.6g} 0 0" rpy="0 0 0"/>\n  </joint>\n')
        return (f'<?xml version="1.0"?>\n<robot name="{self.name}">\n'
                f'  <link name="base_link"/>\n'
                f'  <link name="{j}_link">\n    <visual>{hub}</visual>\n'
                f'    <collision>{hub}</collision>\n  </link>\n'
                f'  <joint name="{j}" type="continuous">\n'
                f'    <parent link="base_link"/><child link="{j}_link"/>\n'
                f'    <axis xyz="0 0 1"/>\n  </joint>\n'
                f'  <link name="{ln}">\n    <visual>{strip}</visual>\n'
                f'    <collision>{strip}</collision>\n  </link>\n'
                f'  <joint name="{ln}_clamp" type="fixed">\n'
                f'    <parent link="{j}_link"/><child link="{ln}"/>\n'
                f'    <origin xyz="{self.hub_radius:.6g} 0 0" rpy="0 0 0"/>\n  </joint>\n'
                f'{acc}</robot>\n')
