"""Finite-segment (rigid finite element) plant: pinocchio rigid-body dynamics of a serial arm
whose elastic links are chains of rigid segments joined by passive spring-damper joints.

Equations of motion over all pinocchio coordinates x (actuated joints and passive joints):

    M(x) ẍ + h(x, ẋ) = S τ − K x − D ẋ + Σ J_lᵀ f_l

with M the joint-space inertia of the whole tree (armature = gear² · rotor inertia on the
actuated joints), K = diag(EI/Δ) and D = diag(β EI/Δ) on the passive joints (D also holds
the joints' viscous friction), S the actuated-joint selector and f_l external wrenches
(pinocchio fext).

Integrator: trapezoidal rule (Newmark β = ¼, γ = ½, "average acceleration") with one
Newton correction per internal step h and one RNEA call:

    x_p = x + h v + h²/2 a,  v_p = v + h a,
    r = RNEA(x_p, v_p, a) + K x_p + D v_p − S τ,   δ = −(M + h/2 D + h²/4 K)⁻¹ r,
    a⁺ = a + δ,  x⁺ = x_p + h²/4 δ,  v⁺ = v_p + h/2 δ.

It is second order, unconditionally stable and energy-conserving for the linear spring-damper
part (the segment modes reach ≈ 600 Hz and, through the joint damping, ζ ≈ 2 — beyond what an
explicit method with one ABA per 0.5 ms step tolerates); the Newton matrix comes from
pinocchio's computeMinverse on a model copy whose armature carries h/2 D + h²/4 K, refreshed
every S_REFRESH steps. docs/tudora.md gives the measured drift and cost.

Damping: for each elastic link β = 2ζ/ω₁, with ω₁ the lowest clamped mode (joints fixed) whose
spring energy lies mostly in that link, at the robot file's ``damping_reference``; stiffness-
proportional damping then gives exactly ζ on that mode when the planes decouple (straight arm).
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pinocchio as pin

from flexarm_msgs_py.values import Wrench
from flexarm_nodes.errors import ModelError, PlantInputError
from flexarm_nodes.models.finite_segment import (
    ArmModel,
    build_model,
    gauge_row,
    kinematic_chain,
    pin_inertia,
)
from flexarm_nodes.models.finite_segment_reference import (
    downstream_tip_body,
    tip_body_frequencies,
)
from flexarm_nodes.models.finite_segment_spec import ArmSpec, parse_arm
from flexarm_nodes.models.finite_segment_urdf import arm_urdf
from flexarm_nodes.models.kinematics import Chain
from flexarm_nodes.models.linear import LinearModel
from flexarm_nodes.models.plant import Capability, Plant
from flexarm_nodes.models.spec import Fields

#: internal steps between refreshes of the trapezoidal step's Newton matrix and M⁻¹
S_REFRESH = 16


def _skew(w: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


def _vector(name: str, value, n: int) -> np.ndarray:
    """A finite float vector of length n, or PlantInputError naming the input."""
    if type(value) is np.ndarray and value.dtype == np.float64 and value.shape == (n,):
        s = float(value @ value)          # finite iff every entry is (barring overflow)
        if s - s == 0.0:
            return value
    try:
        x = np.asarray(value, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise PlantInputError(f'{name} = {value!r}: expected {n} numbers') from None
    if x.size != n:
        raise PlantInputError(f'{name} = {x.tolist()}: expected {n} numbers, got {x.size}')
    if not np.all(np.isfinite(x)):
        raise PlantInputError(f'{name} = {x.tolist()}: must be finite')
    return x


class FiniteSegmentPlant(Plant):
    """A serial arm with finite-segment elastic links (e.g. ``tudora3``, DESIGN §3.1)."""

    capabilities = frozenset({Capability.GRAVITY_TORQUE, Capability.CLOSED_FORM_FREQUENCIES,
                              Capability.ELASTIC_REST})

    def __init__(self, spec: ArmSpec, seed: int = 0) -> None:
        super().__init__()
        self.spec = spec
        self.seed = seed
        arm: ArmModel = build_model(spec)
        self._arm = arm
        self.model = arm.model
        m = self.model
        self._data = m.createData()
        self._odata = m.createData()
        self.nv = m.nv
        self.name = spec.name
        self.joint_names = tuple(j.name for j in spec.joints)
        self.gauge_names = tuple(g.channel.name for g in spec.gauges)
        self.pzt_names = ()
        self.link_names = tuple(lk.name for lk in spec.links)
        self.accel_frame = spec.accel.frame if spec.accel is not None else ''
        self.gauge_channels = tuple(g.channel for g in spec.gauges)
        self.accel_channels = spec.accel.channels if spec.accel is not None else ()
        self.torque_limits = np.array([j.actuator.torque_limit for j in spec.joints])
        self.position_limits = np.array([j.position_limits for j in spec.joints])
        self.velocity_limits = np.array([j.velocity_limit for j in spec.joints])
        self.planner_velocity_limits = np.array([j.planner_velocity for j in spec.joints])
        self.planner_acceleration_limits = np.array(
            [j.planner_acceleration for j in spec.joints])
        self.h = spec.step
        self._act = arm.actuated
        self._pas = arm.passive
        self._perm = np.concatenate([self._act, self._pas])
        self._C = (np.vstack([g.sign * gauge_row(arm, g.link, g.position)
                              for g in spec.gauges])
                   if spec.gauges else np.zeros((0, self.nv)))
        self._K = arm.stiffness.copy()
        self._D = np.zeros(self.nv)
        self._D[self._act] = [j.actuator.viscous_friction for j in spec.joints]
        self._g = np.asarray(spec.gravity, dtype=float)
        self._accel_fid = (m.getFrameId(spec.accel.frame) if spec.accel is not None else -1)
        self._tip_fid = {lk: arm.link_tip[lk] for lk in self.link_names}
        # state and preallocated work buffers
        nv = self.nv
        # state rows a, x, v (views below); predictor Y = [a_p, x_p, v_p, 1] (flat)
        self._X = np.zeros((3, nv))
        self._a, self._q, self._v = self._X[0], self._X[1], self._X[2]
        self._Y = np.zeros(3 * nv + 1)
        self._Y[-1] = 1.0
        self._T = np.eye(3)
        self._r = np.zeros(nv)
        self._corr = np.zeros(3 * nv)     # [δ, h²/4 δ, h/2 δ]
        self._Sc = np.zeros((3 * nv, nv))     # [−A; −h²/4 A; −h/2 A], A = (M + ..)⁻¹
        self._Sc3 = self._Sc.reshape(3, nv, nv)
        self._S_coef = np.zeros(3)
        self._newton_model = pin.Model(m)
        self._newton_data = self._newton_model.createData()
        self._KDU = np.zeros((nv, 2 * nv + 1))   # r = [K D −Sτ] [x_p; v_p; 1] + RNEA
        self._S_dt = -1.0
        self._S_age = 0
        self._lower = np.tril_indices(nv, -1)
        self._Minv_act = np.zeros((nv, len(self._act)))
        self._minv_valid = False
        self._u = np.zeros(nv)          # S τ (applied torques at the actuated dofs)
        self._f = np.zeros(nv)
        self._tmp = np.zeros(nv)
        self._tau = np.zeros(self.n_joints)
        self._fext = pin.StdVec_Force()
        for _ in range(m.njoints):
            self._fext.append(pin.Force.Zero())
        self._fext_on = False
        self._zero_torque = np.zeros(self.n_joints)
        self.damping_coefficients = self._calibrate_damping()
        self._KDU[:, :nv] = np.diag(self._K)
        self._KDU[:, nv:2 * nv] = np.diag(self._D)
        self._KDU_u = self._KDU[:, 2 * nv]
        Y = self._Y
        self._views = (Y[:3 * nv].reshape(3, nv), Y[:nv], Y[nv:2 * nv], Y[2 * nv:3 * nv],
                       Y[nv:], self._corr.reshape(3, nv))
        self._record_max_mode()
        self.reset()

    # ------------------------------------------------------------ set-up
    def _plane_modes(self, q: np.ndarray) -> list[tuple[float, int]]:
        """(ω [rad/s], elastic-link index) of the lowest clamped mode of each elastic link:
        the first mode whose spring energy k φ² lies more than half in that link."""
        hz, phi = self.linearize(q).clamped_modes()
        kel = self._K[self._pas]
        pos = {int(d): i for i, d in enumerate(self._pas)}
        out = []
        for li, el in enumerate(self._arm.elastic_links):
            rows = [pos[int(d)] for d in el.dofs]
            for i in range(hz.size):
                energy = kel * phi[:, i] ** 2
                if energy[rows].sum() > 0.5 * energy.sum():
                    out.append((2 * math.pi * float(hz[i]), li))
                    break
        return out

    def _calibrate_damping(self) -> dict[str, float]:
        """Set D = β K per elastic link with β = 2ζ/ω₁ (module docstring); returns β per link."""
        betas = {}
        for w, li in self._plane_modes(np.asarray(self.spec.damping_reference, dtype=float)):
            el = self._arm.elastic_links[li]
            beta = 2.0 * el.spec.damping_ratio / w if w > 0 else 0.0
            self._D[el.dofs] = beta * self._K[el.dofs]
            betas[el.name] = beta
        return betas

    def _record_max_mode(self) -> None:
        """The stiffest segment mode [Hz] at the damping reference (the trapezoidal step is
        unconditionally stable for the linear spring-damper part; ω_max h only says how well
        that mode is resolved)."""
        hz, _ = self.linearize(np.asarray(self.spec.damping_reference, dtype=float)
                               ).clamped_modes()
        self.max_mode_frequency = float(hz.max()) if hz.size else 0.0

    # ------------------------------------------------------------ state
    def reset(self, q0: Sequence[float] | None = None, dq0: Sequence[float] | None = None,
              *, static: bool = True) -> None:
        n = self.n_joints
        q = np.zeros(n) if q0 is None else _vector('q0', q0, n)
        dq = np.zeros(n) if dq0 is None else _vector('dq0', dq0, n)
        self._q[:] = 0.0
        self._v[:] = 0.0
        self._q[self._act] = q
        self._v[self._act] = dq
        if static:
            self._q[self._pas] = self.static_elastic(q)
        self._tau[:] = 0.0
        self._u[:] = 0.0
        self._fext_on = False
        self.t = 0.0
        self._S_age = S_REFRESH
        self._minv_valid = False
        self._update_accel()

    def set_elastic_state(self, displacement: Sequence[float],
                          velocity: Sequence[float] | None = None) -> None:
        n = len(self._pas)
        self._q[self._pas] = _vector('displacement', displacement, n)
        self._v[self._pas] = 0.0 if velocity is None else _vector('velocity', velocity, n)
        self._S_age = S_REFRESH
        self._minv_valid = False
        self._update_accel()

    def static_elastic(self, q: Sequence[float]) -> np.ndarray:
        """Passive-joint angles at static equilibrium under gravity with the joints at q:
        K η + g_η(q, η) = 0, solved by Newton with pinocchio's gravity derivatives."""
        x = np.zeros(self.nv)
        x[self._act] = np.asarray(q, dtype=float)
        p = self._pas
        if p.size == 0:
            return np.zeros(0)
        d = self._odata
        kp = self._K[p]
        for _ in range(50):
            g = pin.computeGeneralizedGravity(self.model, d, x)
            r = kp * x[p] + g[p]
            dg = pin.computeGeneralizedGravityDerivatives(self.model, d, x)
            J = np.diag(kp) + dg[np.ix_(p, p)]
            step = np.linalg.solve(J, r)
            x[p] -= step
            if np.max(np.abs(step)) < 1e-13:
                break
        else:
            raise ModelError(f'{self.name}: static equilibrium did not converge at q = '
                             f'{np.asarray(q).tolist()} (arm too soft to carry itself?)')
        return x[p].copy()

    # ------------------------------------------------------------ stepping
    def _set_wrenches(self, wrenches: Sequence[Wrench]) -> None:
        """Express each world-frame wrench (applied at the link's tip frame) in the local
        frame of the joint carrying it, about that joint's origin (pinocchio fext)."""
        if not wrenches and not self._fext_on:
            return
        for f in self._fext:
            f.setZero()
        self._fext_on = bool(wrenches)
        if not wrenches:
            return
        d = self._odata
        pin.forwardKinematics(self.model, d, self._q)
        for w in wrenches:
            fid = self._tip_fid.get(w.link)
            if fid is None:
                raise PlantInputError(f'wrench.link = {w.link!r}: expected one of '
                                      f'{", ".join(self.link_names)}')
            force = _vector(f'wrench[{w.link}].force', w.force, 3)
            torque = _vector(f'wrench[{w.link}].torque', w.torque, 3)
            frame = self.model.frames[fid]
            oMi = d.oMi[frame.parentJoint]
            p = (oMi * frame.placement).translation
            R = oMi.rotation
            local = pin.Force(R.T @ force, R.T @ (torque + np.cross(p - oMi.translation, force)))
            self._fext[frame.parentJoint] = self._fext[frame.parentJoint] + local

    def _update_accel(self) -> None:
        """a = ABA(x, v, Sτ − K x − D v) at the current state and inputs."""
        f = self._f
        np.multiply(self._K, self._q, out=f)
        np.multiply(self._D, self._v, out=self._tmp)
        f += self._tmp
        np.subtract(self._u, f, out=f)
        if self._fext_on:
            a = pin.aba(self.model, self._data, self._q, self._v, f, self._fext)
        else:
            a = pin.aba(self.model, self._data, self._q, self._v, f)
        np.copyto(self._a, a)

    def _inputs(self, torque, pzt_voltage, wrenches) -> None:
        tau = _vector('torque', torque, self.n_joints)
        if pzt_voltage is not None and np.asarray(pzt_voltage).size != 0:
            raise PlantInputError(f'pzt_voltage = {np.asarray(pzt_voltage).tolist()}: '
                                  f'{self.name} has no PZT actuators')
        for w in wrenches:
            _vector(f'wrench[{w.link}].force', w.force, 3)
            _vector(f'wrench[{w.link}].torque', w.torque, 3)
        np.clip(tau, -self.torque_limits, self.torque_limits, out=self._tau)
        if wrenches or self._fext_on or not self._minv_valid:
            self._u[self._act] = self._tau
            self._set_wrenches(wrenches)
            self._update_accel()
        elif not np.array_equal(self._u[self._act], self._tau):
            # same state, new torque: Δa = M⁻¹ S Δτ (M⁻¹ from the last Newton-matrix refresh)
            d_tau = self._tau - self._u[self._act]
            self._u[self._act] = self._tau
            self._a += self._Minv_act @ d_tau

    def _mass_matrix(self, x: np.ndarray) -> np.ndarray:
        """M(x) from CRBA, symmetric (pinocchio fills at least the upper triangle)."""
        M = pin.crba(self.model, self._odata, x).copy()
        M[self._lower] = M.T[self._lower]
        return M

    def _sym(self, A: np.ndarray) -> np.ndarray:
        """Fill the lower triangle from the upper one (in place; pinocchio fills the upper)."""
        A[self._lower] = A.T[self._lower]
        return A

    def _iteration_matrix(self, dt: float) -> None:
        """S = −(M(x) + h/2 D + h²/4 K)⁻¹, the Newton matrix of the trapezoidal step, and the
        actuated columns of M⁻¹ (for torque changes). Both come from pinocchio's O(n²)
        computeMinverse; the diagonal h/2 D + h²/4 K enters as extra armature of a copy of
        the model, so no dense factorisation is needed."""
        if self._S_dt != dt:
            self._newton_model.armature[:] = (self.model.armature + 0.5 * dt * self._D
                                              + 0.25 * dt * dt * self._K)
            self._S_coef[:] = (-1.0, -0.25 * dt * dt, -0.5 * dt)
            self._S_dt = dt
        A = self._sym(pin.computeMinverse(self._newton_model, self._newton_data, self._q))
        np.multiply.outer(self._S_coef, A, out=self._Sc3)
        Mi = self._sym(pin.computeMinverse(self.model, self._odata, self._q))
        np.copyto(self._Minv_act, Mi[:, self._act])
        self._minv_valid = True
        self._S_age = 0

    def _integrate(self, dt: float, n: int) -> None:
        """n trapezoidal (Newmark β = ¼, γ = ½) steps of dt with the inputs held.

        Predictor x_p = x + h v + h²/2 a, v_p = v + h a; one Newton correction
        δ = S r, r = RNEA(x_p, v_p, a) + K x_p + D v_p − Sτ; then a⁺ = a + δ,
        x⁺ = x_p + h²/4 δ, v⁺ = v_p + h/2 δ. S is refreshed every `S_REFRESH` steps."""
        model, data = self.model, self._data
        X, r, corr = self._X, self._r, self._corr
        Y3, a_p, x_p, v_p, y_aug, corr3 = self._views
        KDU = self._KDU
        np.negative(self._u, out=self._KDU_u)
        if self._S_dt != dt:
            # rows (a, x, v) ← (a, x, v): a_p = a, x_p = x + h v + h²/2 a, v_p = v + h a
            self._T[:] = [[1.0, 0.0, 0.0], [0.5 * dt * dt, 1.0, dt], [dt, 0.0, 1.0]]
            self._iteration_matrix(dt)
        T, Sc = self._T, self._Sc
        fext = self._fext if self._fext_on else None
        rnea = pin.rnea
        dot, add = np.dot, np.add
        for _ in range(n):
            if self._S_age >= S_REFRESH:
                self._iteration_matrix(dt)
            self._S_age += 1
            dot(T, X, out=Y3)
            if fext is None:
                tau = rnea(model, data, x_p, v_p, a_p)
            else:
                tau = rnea(model, data, x_p, v_p, a_p, fext)
            dot(KDU, y_aug, out=r)
            add(r, tau, out=r)
            dot(Sc, r, out=corr)
            add(Y3, corr3, out=X)
        self.t += n * dt

    def _substeps(self, dt: float) -> tuple[float, int]:
        dt = float(dt)
        if not (math.isfinite(dt) and dt > 0):
            raise PlantInputError(f'dt = {dt!r}: must be a finite number > 0 [s]')
        n = max(1, math.ceil(dt / self.h - 1e-9))
        return dt / n, n

    def step(self, dt: float, torque: np.ndarray, pzt_voltage: np.ndarray | None = None,
             wrenches: Sequence[Wrench] = ()) -> None:
        h, n = self._substeps(dt)
        self._inputs(torque, pzt_voltage, wrenches)
        self._integrate(h, n)

    def step_n(self, dt: float, n: int, torque: np.ndarray,
               pzt_voltage: np.ndarray | None = None, wrenches: Sequence[Wrench] = ()) -> None:
        """n steps of dt with held inputs (equal to n calls of `step`; wrench frames are
        re-expressed once per call)."""
        h, m = self._substeps(dt)
        self._inputs(torque, pzt_voltage, wrenches)
        self._integrate(h, m * int(n))

    # ------------------------------------------------------------ outputs
    def joint_positions(self) -> np.ndarray:
        return self._q[self._act]

    def joint_velocities(self) -> np.ndarray:
        return self._v[self._act]

    def applied_torque(self) -> np.ndarray:
        return self._tau.copy()

    def strain(self) -> np.ndarray:
        """ε_g = 1e6 c κ(s_g), κ from the passive angles (finite_segment.gauge_row) [µε]."""
        return self._C @ self._q

    def elastic_state(self) -> tuple[np.ndarray, np.ndarray]:
        """(passive-joint angles [rad], rates [rad/s]) in `elastic_names` order."""
        return self._q[self._pas].copy(), self._v[self._pas].copy()

    def tip_acceleration(self) -> np.ndarray:
        """Specific force at the accelerometer in its frame: a_classical − Rᵀ g [m/s²]."""
        if self._accel_fid < 0:
            return np.zeros(3)
        m, d, fid = self.model, self._odata, self._accel_fid
        pin.forwardKinematics(m, d, self._q, self._v, self._a)
        acc = pin.getFrameClassicalAcceleration(m, d, fid, pin.LOCAL).linear
        R = pin.updateFramePlacement(m, d, fid).rotation
        return acc - R.T @ self._g

    def energy(self) -> float:
        """T + V_gravity + V_spring [J]: T = ½ vᵀ M v (armature included)."""
        m, d = self.model, self._odata
        kin = 0.5 * float(self._v @ self._mass_matrix(self._q) @ self._v)
        pot = pin.computePotentialEnergy(m, d, self._q)
        return float(kin + pot + 0.5 * np.dot(self._K, self._q ** 2))

    def arm_polylines(self, exaggeration: float = 1.0) -> list[np.ndarray]:
        x = self._q.copy()
        x[self._pas] *= float(exaggeration)
        d = self._odata
        pin.forwardKinematics(self.model, d, x)
        out = []
        for lk in self.link_names:
            pts = [(d.oMi[j] * pl).translation for j, pl in self._arm.link_points[lk]]
            out.append(np.array(pts))
        return out

    def natural_frequencies(self, q: Sequence[float] | None = None) -> np.ndarray:
        return self.linearize(q).clamped_modes()[0]

    def _full(self, q: Sequence[float] | None) -> np.ndarray:
        x = np.zeros(self.nv)
        qa = self.joint_positions() if q is None else _vector('q', q, self.n_joints)
        x[self._act] = qa
        x[self._pas] = self.static_elastic(qa)
        return x

    def linearize(self, q: Sequence[float] | None = None) -> LinearModel:
        """About (q, static η(q)) at rest: M = CRBA, K = diag(k) + ∂g/∂x, D = diag(d),
        B = [I; 0], C_strain = gauge rows, accelerometer: f = Rᵀ(a − g) ⇒
        δf = J_lin δẍ − [Rᵀg]× J_ang δx (LOCAL frame Jacobians)."""
        x = self._full(q)
        m, d = self.model, self._odata
        M = self._mass_matrix(x)
        G = pin.computeGeneralizedGravityDerivatives(m, d, x)
        K = np.diag(self._K) + G
        K = 0.5 * (K + K.T)
        D = np.diag(self._D)
        P = self._perm
        ix = np.ix_(P, P)
        nj = self.n_joints
        B = np.zeros((self.nv, nj))
        B[:nj, :nj] = np.eye(nj)
        Ca = np.zeros((3, self.nv))
        Cd = np.zeros((3, self.nv))
        if self._accel_fid >= 0:
            J = pin.computeFrameJacobian(m, d, x, self._accel_fid, pin.LOCAL)
            R = pin.updateFramePlacement(m, d, self._accel_fid).rotation
            Ca = J[:3, P]
            Cd = -_skew(R.T @ self._g) @ J[3:, P]
        return LinearModel(q=x[self._act].copy(), n_joints=nj, M=M[ix], D=D[ix], K=K[ix],
                           B=B, C_strain=self._C[:, P], C_accel_acc=Ca, C_accel_disp=Cd,
                           elastic_names=self.elastic_names, gauge_names=self.gauge_names)

    def kinematics(self) -> Chain:
        return kinematic_chain(self.spec)

    @property
    def elastic_names(self) -> tuple[str, ...]:
        return self._arm.passive_names

    def urdf(self) -> str:
        lim = {j.name: (*j.position_limits, j.velocity_limit, j.actuator.torque_limit)
               for j in self.spec.joints}
        return arm_urdf(self._arm, lim)

    #: what closed_form_frequencies() is (for reports printing it next to the model)
    closed_form_note = ('Euler-Bernoulli cantilever per elastic link with the downstream arm '
                        'as a rigid tip body (q = 0, joints clamped, no gravity)')

    def closed_form_frequencies(self, n: int = 3) -> np.ndarray:
        """Continuum reference [Hz]: per elastic link, the clamped Euler–Bernoulli modes with
        everything downstream as a rigid tip body (q = 0, no gravity; exact when the
        downstream arm is rigid in that plane, models/finite_segment_reference.py); the n
        lowest over all links, ascending."""
        out: list[float] = []
        for el in self._arm.elastic_links:
            e = el.spec
            lk = self.spec.link(el.name)
            tip_place = pin.SE3(np.eye(3), np.array([e.length - e.spring_positions()[-1],
                                                      0.0, 0.0]))
            m, s, J = downstream_tip_body(self.model, el.joint_ids[-1], tip_place,
                                          pin_inertia(lk.tip), e.bending_axis)
            out.extend(tip_body_frequencies(n, e.length, e.EI, e.density * e.area, m, s, J))
        return np.sort(np.array(out))[:n]

    def gravity_torque(self, q: Sequence[float] | None = None) -> np.ndarray:
        """Joint torques [N·m] holding the arm at rest at q (static η(q))."""
        x = self._full(q)
        return pin.computeGeneralizedGravity(self.model, self._odata, x)[self._act].copy()

    def elastic_rest(self, q: Sequence[float] | None = None) -> np.ndarray:
        """Passive-joint angles at static equilibrium at q (default: current joints)."""
        return self.static_elastic(self.joint_positions() if q is None else q)

    @property
    def internal_step(self) -> float:
        """The fixed integration step h of the robot file [s]."""
        return float(self.h)

    @property
    def n_report(self) -> int:
        """Elastic modes worth reporting: one per elastic link plane."""
        return sum(1 for lk in self.spec.links if lk.elastic is not None)


def build(fields: Fields, path: Path, seed: int = 0) -> FiniteSegmentPlant:
    """The plant of a ``model: finite_segment`` robot file (registry entry point). The
    dynamics are deterministic; `seed` is kept for the sensor banks the caller builds from
    `gauge_channels` / `accel_channels`. Raises ConfigError naming the bad field."""
    return FiniteSegmentPlant(parse_arm(fields), seed)
