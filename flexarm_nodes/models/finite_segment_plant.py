"""Finite-segment (rigid finite element) plant: pinocchio rigid-body dynamics of a serial arm
whose elastic links are chains of rigid segments joined by passive spring-damper joints.

Equations of motion over all pinocchio coordinates x (actuated joints and passive joints):

    M(x) ẍ + h(x, ẋ) = S τ − K x − D ẋ + Σ J_lᵀ f_l

with M the joint-space inertia of the whole tree (armature = gear² · rotor inertia on the
actuated joints), K = diag(EI/Δ) and D = diag(β EI/Δ) on the passive joints (D also holds
the joints' viscous friction), S the actuated-joint selector and f_l external wrenches
(pinocchio fext).

Integrator: trapezoidal rule (Newmark β = ¼, γ = ½, "average acceleration"), Newton's method
on the step's acceleration with a held Newton matrix:

    x_p = x + h v + h²/2 a,  v_p = v + h a,
    r = RNEA(x_p, v_p, a) + K x_p + D v_p − S τ,   δ = −(M + h/2 D + h²/4 K)⁻¹ r,
    a⁺ = a + δ,  x⁺ = x_p + h²/4 δ,  v⁺ = v_p + h/2 δ,

and further corrections δ_k from the residual at (x⁺, v⁺, a⁺) where needed (below). It is
second order, unconditionally stable and energy-conserving for the linear spring-damper part
(the segment modes reach ≈ 600 Hz and, through the joint damping, ζ ≈ 2 — beyond what an
explicit method with one ABA per 0.5 ms step tolerates) *provided the corrections converge*:
a single correction leaves the fraction ε = I − J(x) J(x_ref)⁻¹ of the residual, and a Newton
matrix J(x_ref) built at a configuration the arm has since left (M(x) smaller than M(x_ref))
turns that remainder into a growth of the stiff segment modes by a factor per step
(docs/tudora.md, "Integration stability"). Hence:

- the Newton matrix (pinocchio's computeMinverse on a model copy whose armature carries
  h/2 D + h²/4 K) is rebuilt every 16 steps at most, sooner once the actuated joints may have
  moved 0.02 rad (bound from |v| and |a| at the rebuild), and whenever the set of active
  stop contacts changes;
- every 8th step takes a second correction and compares it with the first: if the iteration
  does not contract by 0.25, the plant rebuilds the matrix every step and iterates (at most
  8 corrections) until a step contracts again (:class:`NewtonSettings`);
- hard stops enter the residual as spring–dampers about the stop and their stiffness and
  damping enter the Newton matrix (models/finite_segment_limits.py), the motor torque follows
  the torque–speed line at the predicted speed (models/physical_limits.py);
- a non-finite state or a mechanical energy above `energy_bound` raises
  PlantDivergedError (one line with t and the quantity); the plant never returns NaN.

Damping: for each elastic link β = 2ζ/ω₁, with ω₁ the lowest clamped mode (joints fixed) whose
spring energy lies mostly in that link, at the robot file's ``damping_reference``; stiffness-
proportional damping then gives exactly ζ on that mode when the planes decouple (straight arm).
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

from flexarm_msgs_py.values import FrameTransform, Wrench
from flexarm_nodes.errors import ModelError, PlantDivergedError, PlantInputError
from flexarm_nodes.models import finite_segment_frames as frames
from flexarm_nodes.models.finite_segment import (
    ArmModel,
    build_model,
    gauge_row,
    kinematic_chain,
    pin_inertia,
)
from flexarm_nodes.models.finite_segment_limits import (
    JointLimitTerms,
    arm_limits,
    check_contacts,
)
from flexarm_nodes.models.finite_segment_reference import (
    downstream_tip_body,
    tip_body_frequencies,
)
from flexarm_nodes.models.finite_segment_spec import ArmSpec, parse_arm
from flexarm_nodes.models.finite_segment_urdf import arm_urdf
from flexarm_nodes.models.finite_segment_visuals import link_shapes
from flexarm_nodes.models.kinematics import Chain
from flexarm_nodes.models.linear import LinearModel
from flexarm_nodes.models.physical_limits import (
    PhysicalLimits,
    stop_energy,
    stop_torque,
)
from flexarm_nodes.models.plant import Capability, Plant
from flexarm_nodes.models.spec import Fields

#: PlantDivergedError above this multiple of the reference energy (kinetic energy at the
#: joints' velocity limits plus twice the arm's weight times its reach)
ENERGY_BOUND_FACTOR = 100.0
#: PlantDivergedError once the sum of the state entries (rad, rad/s, rad/s²) exceeds this
#: in magnitude (the energy bound, checked at every Newton-matrix rebuild, comes first)
STATE_BOUND = 1e100


@dataclass(frozen=True)
class NewtonSettings:
    """How the trapezoidal step solves for its acceleration (module docstring)."""

    #: internal steps a Newton matrix is used at most [-] (>= 1)
    refresh_steps: int = 16
    #: rebuild before the actuated joints may have moved this far since the last rebuild
    #: [rad] (bound from the largest |v| and |a| at the rebuild; inf: by age only). The
    #: stale-matrix growth of tudora3 sets in between 0.05 and 0.1 rad (docs/tudora.md).
    refresh_motion: float = 0.02
    #: every probe_every-th internal step takes a second correction to check that the
    #: iteration contracts [-] (0: never; the single-correction scheme)
    probe_every: int = 8
    #: healthy if the second correction is at most this fraction of the first [-]; the
    #: ratio stays below 0.15 in tudora3's free falls and stop impacts with a fresh enough
    #: matrix, and exceeds 0.3 where a stale one makes the segment modes grow
    contraction: float = 0.25
    #: corrections below this 2-norm count as converged [rad/s², over all coordinates]
    atol: float = 1e-6
    #: Newton corrections per internal step, at most [-] (>= 1)
    max_corrections: int = 8

    def __post_init__(self) -> None:
        for name, low in (('refresh_steps', 1), ('probe_every', 0), ('max_corrections', 2)):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < low:
                raise ValueError(f'NewtonSettings.{name} = {v!r}: expected an integer >= {low}')
        for name in ('refresh_motion', 'contraction', 'atol'):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and v > 0):
                raise ValueError(f'NewtonSettings.{name} = {v!r}: expected a number > 0')

    @classmethod
    def single_correction(cls) -> NewtonSettings:
        """The scheme before docs/tudora.md's "Integration stability" fix: one correction
        per step, the Newton matrix rebuilt every 16 steps whatever the arm does."""
        return cls(refresh_motion=math.inf, probe_every=0)


@dataclass
class NewtonStats:
    """Counters of the trapezoidal step's Newton iteration since the plant was built:
    Newton-matrix rebuilds, probe steps (a second correction), corrections beyond the first,
    probes that found the iteration not contracting (converging mode entered) and steps that
    reached max_corrections."""

    rebuilds: int = 0
    probes: int = 0
    corrections: int = 0
    unhealthy: int = 0
    unconverged: int = 0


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
    """A serial arm with finite-segment elastic links (e.g. ``tudora3``;
    docs/architecture.md#robots)."""

    capabilities = frozenset({Capability.GRAVITY_TORQUE, Capability.CLOSED_FORM_FREQUENCIES,
                              Capability.ELASTIC_REST, Capability.STATIC_STRAIN})

    def __init__(self, spec: ArmSpec, seed: int = 0,
                 newton: NewtonSettings | None = None) -> None:
        super().__init__()
        self.spec = spec
        self.seed = seed
        self.newton = newton or NewtonSettings()
        self._static_guess: np.ndarray | None = None   # last static η (warm start)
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
        self._limits = arm_limits(spec)
        self.position_limits = np.array([j.position_limits for j in spec.joints])
        self.velocity_limits = np.array([j.velocity_limit for j in spec.joints])
        self.planner_velocity_limits = np.array([j.planner_velocity for j in spec.joints])
        self.planner_acceleration_limits = np.array(
            [j.planner_acceleration for j in spec.joints])
        self.h = spec.step
        self._act = arm.actuated
        self._pas = arm.passive
        self._perm = np.concatenate([self._act, self._pas])
        self._act_list = [int(i) for i in self._act]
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
        # state X = [a, x, v, 1] (flat; rows a, x, v as views), predictor Y likewise
        self._Xf = np.zeros(3 * nv + 1)
        self._Xf[-1] = 1.0
        self._ones = np.ones(3 * nv + 1)
        self._X = self._Xf[:3 * nv].reshape(3, nv)
        self._a, self._q, self._v = self._X[0], self._X[1], self._X[2]
        self._Y = np.zeros(3 * nv + 1)
        self._Y[-1] = 1.0
        self._T = np.eye(3)
        self._corr = np.zeros(3 * nv)     # [δ, h²/4 δ, h/2 δ]
        self._delta = self._corr[:nv]
        self._Sc = np.zeros((3 * nv, nv))     # [−A; −h²/4 A; −h/2 A], A = (M + ..)⁻¹
        self._Sc3 = self._Sc.reshape(3, nv, nv)
        self._S_coef = np.zeros(3)
        self._newton_model = pin.Model(m)
        self._newton_data = self._newton_model.createData()
        # r = [K D −Sτ−k x_stop] [x; v; 1] + RNEA; the rows below nv are the limit guards
        self._terms = JointLimitTerms(self._limits, self._act, nv)
        n_guard = self._terms.G.shape[0]
        self._KDU = np.zeros((nv + n_guard, 2 * nv + 1))
        self._terms.attach(self._KDU[nv:])
        self._rg = np.zeros(nv + n_guard)
        self._r = self._rg[:nv]
        self._guard = self._rg[nv:]
        self._limited = self._terms.active
        self._lim_on = False             # a motor was cut in the last step
        self._k_stop = np.zeros(nv)      # active stop stiffness / damping per coordinate
        self._d_stop = np.zeros(nv)
        self._S_dt = -1.0
        self._arm_stale = True           # the Newton model's armature needs recomputing
        self._S_age = 0
        self._S_allow = self.newton.refresh_steps
        self._n_steps = 0                # internal steps since reset (probe schedule)
        self._converging = False
        self._failure = ''
        self.newton_stats = NewtonStats()
        self._lower = np.tril_indices(nv, -1)
        self._Minv_act = np.zeros((nv, len(self._act)))
        self._minv_valid = False
        self._u = np.zeros(nv)          # S τ (applied torques at the actuated dofs)
        self._f = np.zeros(nv)
        self._tmp = np.zeros(nv)
        self._tau = np.zeros(self.n_joints)       # held command, clipped [N·m]
        self._tau_in = np.zeros(self.n_joints)
        self._stop_off = np.zeros(nv)              # k_stop x_stop of the active contacts
        self._fext = pin.StdVec_Force()
        for _ in range(m.njoints):
            self._fext.append(pin.Force.Zero())
        self._fext_on = False
        self._zero_torque = np.zeros(self.n_joints)
        self.damping_coefficients = self._calibrate_damping()
        self._KDU[:nv, :nv] = np.diag(self._K)
        self._KDU[:nv, nv:2 * nv] = np.diag(self._D)
        self._KDU_u = self._KDU[:nv, 2 * nv]
        Y = self._Y
        self._views = (Y[:3 * nv].reshape(3, nv), Y[:nv], Y[nv:2 * nv], Y[2 * nv:3 * nv],
                       Y[nv:], self._corr.reshape(3, nv))
        self._record_max_mode()
        check_contacts(spec, self._contact_inertia(), self.h)
        self.energy_bound = ENERGY_BOUND_FACTOR * self._reference_energy()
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
        self._n_steps = 0
        self._failure = ''
        self._converging = False
        self._terms.reset()
        self._set_stops(rebuild=False)
        self._sync_u()
        self._lim_on = False
        self._restart()

    def set_elastic_state(self, displacement: Sequence[float],
                          velocity: Sequence[float] | None = None) -> None:
        n = len(self._pas)
        self._q[self._pas] = _vector('displacement', displacement, n)
        self._v[self._pas] = 0.0 if velocity is None else _vector('velocity', velocity, n)
        self._restart()

    def _restart(self) -> None:
        """After a state change: the Newton matrix and M⁻¹ are rebuilt before the next step,
        the acceleration is evaluated afresh."""
        self._S_age = self._S_allow = self.newton.refresh_steps
        self._minv_valid = False
        self._update_accel()

    def static_elastic(self, q: Sequence[float]) -> np.ndarray:
        """Passive-joint angles at static equilibrium under gravity with the joints at q:
        K η + g_η(q, η) = 0, solved by Newton with pinocchio's gravity derivatives, started
        from the last solution (a nearby q converges in one or two iterations: the brake and
        the controllers' feed-forward evaluate it every cycle while the arm moves)."""
        p = self._pas
        if p.size == 0:
            return np.zeros(0)
        qa = np.asarray(q, dtype=float)
        starts = [np.zeros(p.size)] if self._static_guess is None else \
            [self._static_guess, np.zeros(p.size)]
        for eta0 in starts:                  # the last solution, else the straight arm
            eta = self._static_newton(qa, eta0)
            if eta is not None:
                self._static_guess = eta
                return eta.copy()
        self._static_guess = None
        raise ModelError(f'{self.name}: static equilibrium did not converge at q = '
                         f'{qa.tolist()} (arm too soft to carry itself?)')

    def _static_newton(self, q: np.ndarray, eta0: np.ndarray) -> np.ndarray | None:
        """Newton on K η + g_η(q, η) = 0 from η0; None if it does not converge in 50."""
        x = np.zeros(self.nv)
        x[self._act] = q
        p = self._pas
        x[p] = eta0
        d = self._odata
        kp = self._K[p]
        for _ in range(50):
            g = pin.computeGeneralizedGravity(self.model, d, x)
            r = kp * x[p] + g[p]
            dg = pin.computeGeneralizedGravityDerivatives(self.model, d, x)
            J = np.diag(kp) + dg[np.ix_(p, p)]
            step = np.linalg.solve(J, r)
            x[p] -= step
            if not np.all(np.isfinite(step)):
                return None
            if np.max(np.abs(step)) < 1e-13:
                return x[p].copy()
        return None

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
        """a = ABA(x, v, Sτ + τ_stop − K x − D v) at the current state and inputs, with
        τ_stop the stop contacts at the current state (physical_limits.stop_torque)."""
        f = self._f
        np.multiply(self._K, self._q, out=f)
        np.multiply(self._D, self._v, out=self._tmp)
        f += self._tmp
        np.subtract(self._u, f, out=f)
        if self._limits.has_stops:
            f[self._act] += stop_torque(self._q[self._act], self._v[self._act], self._limits)
        if self._fext_on:
            a = pin.aba(self.model, self._data, self._q, self._v, f, self._fext)
        else:
            a = pin.aba(self.model, self._data, self._q, self._v, f)
        np.copyto(self._a, a)

    def _inputs(self, torque, pzt_voltage, wrenches) -> None:
        if self._failure:
            raise PlantDivergedError(self._failure)
        tau = _vector('torque', torque, self.n_joints)
        if pzt_voltage is not None and np.asarray(pzt_voltage).size != 0:
            raise PlantInputError(f'pzt_voltage = {np.asarray(pzt_voltage).tolist()}: '
                                  f'{self.name} has no PZT actuators')
        for w in wrenches:
            _vector(f'wrench[{w.link}].force', w.force, 3)
            _vector(f'wrench[{w.link}].torque', w.torque, 3)
        new = self._tau_in
        np.clip(tau, -self.torque_limits, self.torque_limits, out=new)
        changed = new.tolist() != self._tau.tolist()        # cheaper than array_equal
        if changed:
            np.copyto(self._tau, new)
        cut = False
        if changed and self._limited:
            cut = self._terms.set_command(self._tau, self._v)
        if not (changed or wrenches or self._fext_on):
            return
        # the motor torque the new command gives at the current speeds (torque–speed line)
        tau_m = self._tau
        if cut:
            terms, v = self._terms, self._v
            tau_m = np.array([terms.motor(i, float(v[d])) for i, d in enumerate(terms.dof)])
            self._lim_on = True              # the next step evaluates the motor laws
        if wrenches or self._fext_on:
            self._u[self._act] = tau_m
            self._sync_u()
            self._set_wrenches(wrenches)
            self._update_accel()
        else:
            # same state, new torque: Δa = M⁻¹ S Δτ (M⁻¹ at the current configuration)
            if not self._minv_valid:
                Mi = self._sym(pin.computeMinverse(self.model, self._odata, self._q))
                np.copyto(self._Minv_act, Mi[:, self._act])
                self._minv_valid = True
            d_tau = tau_m - self._u[self._act]
            self._u[self._act] = tau_m
            self._sync_u()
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
        """S = −(M(x) + h/2 (D + d_stop) + h²/4 (K + k_stop))⁻¹, the Newton matrix of the
        trapezoidal step, from pinocchio's O(n²) computeMinverse: the diagonal enters as
        extra armature of a copy of the model, so no dense factorisation is needed. Also
        sets how many steps it may be used (`_rebuild_interval`) and checks the energy."""
        if self._S_dt != dt or self._arm_stale:
            # rows (a, x, v) ← (a, x, v): a_p = a, x_p = x + h v + h²/2 a, v_p = v + h a
            self._T[:] = [[1.0, 0.0, 0.0], [0.5 * dt * dt, 1.0, dt], [dt, 0.0, 1.0]]
            self._S_coef[:] = (-1.0, -0.25 * dt * dt, -0.5 * dt)
            self._S_dt = dt
            self._newton_model.armature = (self.model.armature
                                           + 0.5 * dt * (self._D + self._d_stop)
                                           + 0.25 * dt * dt * (self._K + self._k_stop))
            self._arm_stale = False
        A = self._sym(pin.computeMinverse(self._newton_model, self._newton_data, self._q))
        np.multiply.outer(self._S_coef, A, out=self._Sc3)
        self._minv_valid = False
        self._S_age = 0
        self._S_allow = 1 if self._converging else self._rebuild_interval(dt)
        self.newton_stats.rebuilds += 1
        self._check_energy()

    def _rebuild_interval(self, dt: float) -> int:
        """Steps n ≤ refresh_steps until the actuated joints may have moved refresh_motion
        Δ: n h |v| + (n h)²/2 |a| ≤ Δ with the largest |v|, |a| of the joints now."""
        cfg = self.newton
        dq = cfg.refresh_motion
        if not math.isfinite(dq):
            return cfg.refresh_steps
        v, a = self._v.tolist(), self._a.tolist()
        va = max(abs(v[i]) for i in self._act_list)
        aa = max(abs(a[i]) for i in self._act_list)
        disc = va * va + 2.0 * aa * dq
        if not disc > 0.0:
            return cfg.refresh_steps
        t = 2.0 * dq / (va + math.sqrt(disc))
        return max(1, min(cfg.refresh_steps, int(t / dt)))

    # ------------------------------------------------------------ limits
    def _set_stops(self, rebuild: bool, dt: float = 0.0) -> None:
        """Make the active stop contacts (JointLimitTerms.code) the linear spring–dampers of
        the step: stiffness and damping on the residual's diagonal, the stop position in its
        constant column, and (rebuild) in the Newton matrix."""
        terms, nv, KDU = self._terms, self.nv, self._KDU
        for i, dof in enumerate(terms.dof):
            on = terms.code[i] != 0
            k = terms.k[i] if on else 0.0
            d = terms.d[i] if on else 0.0
            self._k_stop[dof] = k
            self._d_stop[dof] = d
            self._stop_off[dof] = k * terms.x_stop(i)
            KDU[dof, dof] = self._K[dof] + k
            KDU[dof, nv + dof] = self._D[dof] + d
        self._arm_stale = True
        if rebuild:
            self._iteration_matrix(dt)

    def _sync_u(self) -> None:
        """The residual's constant column: −(S τ_m + k_stop x_stop); call after changing
        either."""
        np.add(self._u, self._stop_off, out=self._KDU_u)
        np.negative(self._KDU_u, out=self._KDU_u)

    def _apply_limits(self, dt: float) -> bool:
        """Motor torque and stop contacts at the predicted state of this step
        (finite_segment_limits.JointLimitTerms); True if the residual changed."""
        _, _, x_p, v_p, _, _ = self._views
        terms, u = self._terms, self._u
        stops = terms.update(x_p, v_p)
        changed = stops
        for i, dof in enumerate(terms.dof):
            tm = terms.tau_m[i]
            if u[dof] != tm:
                u[dof] = tm
                changed = True
        if stops:
            self._set_stops(True, dt)
        self._lim_on = terms.cutting
        if changed:
            self._sync_u()
        return changed

    # ------------------------------------------------------------ checks
    def _diverged(self, what: str) -> PlantDivergedError:
        self._failure = f'{self.name}: integration diverged at t = {self.t:.6g} s: {what}'
        return PlantDivergedError(self._failure)

    def _check_finite(self) -> None:
        """PlantDivergedError if a state entry is not finite or beyond STATE_BOUND (an
        overflow on its way)."""
        s = float(np.dot(self._ones, self._Xf))   # NaN/inf iff an entry is
        if s - s == 0.0 and -STATE_BOUND < s < STATE_BOUND:
            return
        bad = int(np.count_nonzero(~np.isfinite(self._X)))
        if bad:
            raise self._diverged(f'{bad} of {self._X.size} state entries (accelerations, '
                                 f'angles, rates) are not finite')
        big = float(np.max(np.abs(self._X)))
        raise self._diverged(f'a state entry (acceleration, angle or rate) reached {big:.3g} '
                             f'(bound {STATE_BOUND:g} on their sum)')

    def _check_energy(self) -> None:
        """Kinetic + elastic (springs and stops) energy against `energy_bound` [J]."""
        self._check_finite()
        kin = pin.computeKineticEnergy(self.model, self._odata, self._q, self._v)
        np.multiply(self._q, self._q, out=self._tmp)
        e = kin + 0.5 * float(np.dot(self._K, self._tmp))
        if e > self.energy_bound:
            vmax = float(np.max(np.abs(self._v[self._act])))
            raise self._diverged(f'kinetic + elastic energy {e:.3g} J exceeds the bound '
                                 f'{self.energy_bound:.3g} J (fastest joint {vmax:.3g} rad/s)')

    def _contact_inertia(self) -> np.ndarray:
        """1 / (M⁻¹)_ii per joint at the damping reference [kg·m²]: the inertia a joint
        shows at high frequency (a stop contact), elastic coordinates free."""
        x = np.zeros(self.nv)
        x[self._act] = self.spec.damping_reference
        Mi = self._sym(pin.computeMinverse(self.model, self._odata, x))
        return 1.0 / np.diag(Mi)[self._act]

    def _reference_energy(self) -> float:
        """Kinetic energy with each joint at its velocity limit (M at the damping reference)
        plus twice the arm's weight times its reach from the base [J]."""
        x = np.zeros(self.nv)
        x[self._act] = self.spec.damping_reference
        kin = 0.5 * float(np.sum(np.diag(self._mass_matrix(x))[self._act]
                                 * self.velocity_limits ** 2))
        d = self._odata
        pin.framesForwardKinematics(self.model, d, np.zeros(self.nv))
        reach = max(float(np.linalg.norm(f.translation)) for f in d.oMf)
        weight = pin.computeTotalMass(self.model) * float(np.linalg.norm(self._g))
        return kin + 2.0 * weight * reach

    # ------------------------------------------------------------ integration
    def _integrate(self, dt: float, n: int) -> None:
        """n trapezoidal (Newmark β = ¼, γ = ½) steps of dt with the inputs held (module
        docstring): predictor, limits, one Newton correction, further corrections on probe
        steps and while converging."""
        model, data = self.model, self._data
        X, corr = self._X, self._corr
        Y3, a_p, x_p, v_p, y_aug, corr3 = self._views
        KDU, rg, r, guard = self._KDU, self._rg, self._r, self._guard
        if self._S_dt != dt:
            self._iteration_matrix(dt)
        T, Sc = self._T, self._Sc
        fext = self._fext if self._fext_on else None
        rnea = pin.rnea
        dot, add = np.dot, np.add
        limited = self._limited
        probe = self.newton.probe_every or 0
        for _ in range(n):
            if self._S_age >= self._S_allow:
                self._iteration_matrix(dt)
            self._S_age += 1
            dot(T, X, out=Y3)
            dot(KDU, y_aug, out=rg)
            if limited and (self._lim_on or max(guard.tolist()) > 0.0) and \
                    self._apply_limits(dt):
                dot(KDU, y_aug, out=rg)
            if fext is None:
                tau = rnea(model, data, x_p, v_p, a_p)
            else:
                tau = rnea(model, data, x_p, v_p, a_p, fext)
            add(r, tau, out=r)
            dot(Sc, r, out=corr)
            add(Y3, corr3, out=X)
            self.t += dt
            self._n_steps += 1
            if probe and (self._converging or self._n_steps % probe == 0):
                self._correct(dt, fext)
        self._check_finite()

    def _correct(self, dt: float, fext) -> None:
        """Corrections δ_k = S r(x, v, a) at the corrected state (k = 2, 3, ...). Healthy if
        ‖δ_2‖ ≤ c ‖δ_1‖ + atol (c = `NewtonSettings.contraction`); otherwise converging
        mode: the Newton matrix is rebuilt every step and each step iterates to
        ‖δ_k‖ ≤ c² ‖δ_1‖ + atol (at most max_corrections) until a step is healthy again."""
        model, data = self.model, self._data
        X, corr, delta = self._X, self._corr, self._delta
        corr3 = self._views[5]
        KDU, rg, r = self._KDU, self._rg, self._r
        x_aug = self._Xf[self.nv:]
        q, v, a = self._q, self._v, self._a
        stats = self.newton_stats
        stats.probes += 1
        d1 = float(delta @ delta)
        cfg = self.newton
        c2 = cfg.contraction * cfg.contraction
        atol2 = cfg.atol * cfg.atol
        goal = c2 * d1 + atol2
        for k in range(1, cfg.max_corrections):
            np.dot(KDU, x_aug, out=rg)
            if fext is None:
                tau = pin.rnea(model, data, q, v, a)
            else:
                tau = pin.rnea(model, data, q, v, a, fext)
            np.add(r, tau, out=r)
            np.dot(self._Sc, r, out=corr)
            np.add(X, corr3, out=X)
            stats.corrections += 1
            dk = float(delta @ delta)
            if k == 1:
                if dk <= goal:
                    self._converging = False
                    return
                if not self._converging:
                    stats.unhealthy += 1
                    self._converging = True
                self._S_allow = 1
                goal = c2 * c2 * d1 + atol2
            elif dk <= goal:
                return
        stats.unconverged += 1

    def _substeps(self, dt: float) -> tuple[float, int]:
        dt = float(dt)
        if not (math.isfinite(dt) and dt > 0):
            raise PlantInputError(f'dt = {dt!r}: must be a finite number > 0 [s]')
        n = max(1, math.ceil(dt / self.h - 1e-9))
        return dt / n, n

    def step(self, dt: float, torque: np.ndarray, pzt_voltage: np.ndarray | None = None,
             wrenches: Sequence[Wrench] = ()) -> None:
        """Advance by dt (⌈dt/h⌉ equal internal steps) holding the inputs. Raises
        PlantInputError for a bad input (state unchanged) and PlantDivergedError if the
        integration leaves its bounds (module docstring)."""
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
        """Motor torque of the last step [N·m]: the command clipped at the torque limit and
        cut by the torque–speed line (stop contact torques are not included)."""
        return self._u[self._act]

    @property
    def physical_limits(self) -> PhysicalLimits:
        """The joints' hard stops, torque–speed line and torque limits (robot file)."""
        return self._limits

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
        """T + V_gravity + V_spring + V_stops [J]: T = ½ vᵀ M v (armature included)."""
        m, d = self.model, self._odata
        kin = 0.5 * float(self._v @ self._mass_matrix(self._q) @ self._v)
        pot = pin.computePotentialEnergy(m, d, self._q)
        return float(kin + pot + 0.5 * np.dot(self._K, self._q ** 2)
                     + stop_energy(self._q[self._act], self._limits))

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
        return arm_urdf(self._arm, lim, link_shapes(self.spec))

    def link_frames(self) -> list[FrameTransform]:
        """Every body (segments included) in its parent at the current state
        (models/finite_segment_frames.py)."""
        return frames.moving_frames(self._arm, self._odata, self._q)

    def fixed_frames(self) -> list[FrameTransform]:
        return frames.fixed_frames(self._arm)

    def description_joint_state(self) -> tuple[tuple[str, ...], np.ndarray, np.ndarray]:
        """Every URDF joint: the actuated joints and the passive ones (`elastic_names`), in
        pinocchio order."""
        names, iq, iv = frames.joint_order(self._arm)
        return names, self._q[iq], self._v[iv]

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

    def static_strain(self, q: Sequence[float] | None = None) -> np.ndarray:
        """Gauge strain [µε] with the arm at rest at q (static η(q): gravity bending)."""
        return self._C @ self._full(q)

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
