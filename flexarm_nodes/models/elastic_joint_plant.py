"""Joint-elastic plant (``model: elastic_joint``, e.g. ``ind6``): the flexible-joint
dynamics of models/elastic_joint.py stepped for plant_sim (ROS-free).

Integrator: classical fourth-order Runge–Kutta on x = [q, θ, q̇, θ̇] with the inputs held,
in equal substeps of each step dt no longer than h_max = RK4_REACH / ρ, where ρ is the
fastest rate of the model (ElasticJointDynamics.fastest_rate: the highest free-motor mode,
the friction's sticking-zone slope and the spring damping over the motor and link
inertias, at q = 0 and at every named pose of the robot file). RK4 is stable for h λ inside
|h λ| ≲ 2.8 on both the imaginary and the negative real axis; RK4_REACH = 1 leaves a
factor 2.8 for poses not sampled. With friction and damping off it conserves the energy to
O(h⁴) per unit time (test/unit/models/test_elastic_joint_energy.py). After every step the
state is checked: a non-finite entry or an energy above `energy_bound` raises
PlantDivergedError, so the plant never returns NaN.

Reported joint positions/velocities are the motor angles θ, θ̇ (rad at the link side);
the frames, the IMU, the URDF joint states and the energy use the link angles q; the elastic
coordinates are the joint deflections η = q − θ.
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pinocchio as pin

from flexarm_msgs_py.values import FrameTransform, Wrench
from flexarm_nodes.errors import PlantDivergedError, PlantInputError
from flexarm_nodes.models import finite_segment_frames as frames
from flexarm_nodes.models.elastic_joint import ElasticJointDynamics
from flexarm_nodes.models.elastic_joint_spec import ElasticJointSpec, parse_elastic_joint
from flexarm_nodes.models.finite_segment import kinematic_chain
from flexarm_nodes.models.finite_segment_plant import _skew
from flexarm_nodes.models.finite_segment_plant import _vector as finite_vector
from flexarm_nodes.models.finite_segment_urdf import arm_urdf
from flexarm_nodes.models.finite_segment_visuals import link_shapes
from flexarm_nodes.models.kinematics import Chain
from flexarm_nodes.models.linear import LinearModel
from flexarm_nodes.models.physical_limits import PhysicalLimits
from flexarm_nodes.models.plant import Capability, Plant
from flexarm_nodes.models.pose_modes import PoseModes
from flexarm_nodes.models.spec import Fields

#: RK4 substep h ≤ RK4_REACH / ρ (module docstring)
RK4_REACH = 1.0
#: PlantDivergedError above this multiple of the reference energy (kinetic energy at the
#: velocity limits plus twice the arm's weight times its reach)
ENERGY_BOUND_FACTOR = 100.0


class ElasticJointPlant(Plant):
    """A serial arm with elastic joints (module docstring; docs/ind6.md)."""

    capabilities = frozenset({Capability.GRAVITY_TORQUE, Capability.CLOSED_FORM_FREQUENCIES,
                              Capability.ELASTIC_REST, Capability.POSE_FREQUENCIES})
    closed_form_note = ('single-joint estimate √(K_j / M_jj) per joint, motors locked, '
                        'other joints rigid, no gravity stiffness (q = 0)')

    def __init__(self, spec: ElasticJointSpec, seed: int = 0) -> None:
        super().__init__()
        arm = spec.arm
        self.spec, self.seed = spec, seed
        self.dyn = ElasticJointDynamics(spec)
        self.model = self.dyn.model
        self._odata = self.model.createData()
        self.name = arm.name
        self.joint_names = tuple(j.name for j in arm.joints)
        self.gauge_names = ()
        self.pzt_names = ()
        self.link_names = tuple(lk.name for lk in arm.links)
        self.accel_frame = arm.accel.frame if arm.accel is not None else ''
        self.gauge_channels = ()
        self.accel_channels = arm.accel.channels if arm.accel is not None else ()
        self.torque_limits = np.array([j.actuator.torque_limit for j in arm.joints])
        self.position_limits = np.array([j.position_limits for j in arm.joints])
        self.velocity_limits = np.array([j.velocity_limit for j in arm.joints])
        self.planner_velocity_limits = np.array([j.planner_velocity for j in arm.joints])
        self.planner_acceleration_limits = np.array(
            [j.planner_acceleration for j in arm.joints])
        self.physical_limits = PhysicalLimits.build(self.n_joints,
                                                    torque_limit=self.torque_limits)
        self.h = float(arm.step)
        n = self.n_joints
        self._g = np.asarray(arm.gravity, dtype=float)
        self._accel_fid = self.model.getFrameId(arm.accel.frame) if arm.accel is not None \
            else -1
        self._tip_fid = {lk: self.dyn.arm.link_tip[lk] for lk in self.link_names}
        poses = [np.zeros(n)] + list(spec.poses.values())
        self.fastest_rate = self.dyn.fastest_rate(poses)
        self.max_substep = RK4_REACH / self.fastest_rate
        self._q, self._th = np.zeros(n), np.zeros(n)
        self._v, self._w = np.zeros(n), np.zeros(n)
        self._tau = np.zeros(n)
        self._fext = pin.StdVec_Force()
        for _ in range(self.model.njoints):
            self._fext.append(pin.Force.Zero())
        self._fext_on = False
        self._failure = ''
        self.energy_bound = ENERGY_BOUND_FACTOR * self._reference_energy()
        self.reset()

    def _reference_energy(self) -> float:
        M = self.dyn.mass_matrix(np.zeros(self.n_joints))
        kin = 0.5 * float(np.sum((np.diag(M) + self.dyn.B) * self.velocity_limits ** 2))
        d = self._odata
        pin.framesForwardKinematics(self.model, d, np.zeros(self.n_joints))
        reach = max(float(np.linalg.norm(f.translation)) for f in d.oMf)
        weight = pin.computeTotalMass(self.model) * float(np.linalg.norm(self._g))
        return kin + 2.0 * weight * reach

    # ------------------------------------------------------------ state
    def reset(self, q0: Sequence[float] | None = None, dq0: Sequence[float] | None = None,
              *, static: bool = True) -> None:
        """Motors at q0 [rad] turning at dq0, links at their static equilibrium under
        gravity (static=True: K (θ − q) = g(q), at rest, no ringing) or undeflected (q = θ);
        the links move with the motors (q̇ = θ̇)."""
        n = self.n_joints
        th = np.zeros(n) if q0 is None else finite_vector('q0', q0, n)
        w = np.zeros(n) if dq0 is None else finite_vector('dq0', dq0, n)
        self._th[:] = th
        self._w[:] = w
        self._q[:] = self.dyn.link_rest(th) if static else th
        self._v[:] = w
        self._tau[:] = 0.0
        self._fext_on = False
        self._failure = ''
        self.t = 0.0

    def set_elastic_state(self, displacement: Sequence[float],
                          velocity: Sequence[float] | None = None) -> None:
        """Joint deflections η = q − θ [rad] and their rates [rad/s] (motors unchanged)."""
        n = self.n_joints
        self._q[:] = self._th + finite_vector('displacement', displacement, n)
        eta_dot = np.zeros(n) if velocity is None else finite_vector('velocity', velocity, n)
        self._v[:] = self._w + eta_dot

    # ------------------------------------------------------------ stepping
    def _inputs(self, torque, pzt_voltage, wrenches) -> None:
        if self._failure:
            raise PlantDivergedError(self._failure)
        tau = finite_vector('torque', torque, self.n_joints)
        if pzt_voltage is not None and np.asarray(pzt_voltage).size != 0:
            raise PlantInputError(f'pzt_voltage = {np.asarray(pzt_voltage).tolist()}: '
                                  f'{self.name} has no PZT actuators')
        local = []
        for w in wrenches:
            fid = self._tip_fid.get(w.link)
            if fid is None:
                raise PlantInputError(f'wrench.link = {w.link!r}: expected one of '
                                      f'{", ".join(self.link_names)}')
            local.append((fid, finite_vector(f'wrench[{w.link}].force', w.force, 3),
                          finite_vector(f'wrench[{w.link}].torque', w.torque, 3)))
        np.clip(tau, -self.torque_limits, self.torque_limits, out=self._tau)
        self._set_wrenches(local)

    def _set_wrenches(self, local) -> None:
        """World-frame wrenches at the links' tip frames → pinocchio joint-local forces
        about each joint's origin (held over the step, at the step's start pose)."""
        if not local and not self._fext_on:
            return
        for f in self._fext:
            f.setZero()
        self._fext_on = bool(local)
        d = self._odata
        pin.forwardKinematics(self.model, d, self._q)
        for fid, force, torque in local:
            frame = self.model.frames[fid]
            oMi = d.oMi[frame.parentJoint]
            p = (oMi * frame.placement).translation
            R = oMi.rotation
            f = pin.Force(R.T @ force, R.T @ (torque + np.cross(p - oMi.translation, force)))
            self._fext[frame.parentJoint] = self._fext[frame.parentJoint] + f

    def _rates(self, q, th, v, w):
        fext = self._fext if self._fext_on else None
        qdd, wd = self.dyn.accelerations(q, th, v, w, self._tau, fext)
        return v, w, np.array(qdd), wd

    def _rk4(self, h: float) -> None:
        q, th, v, w = self._q, self._th, self._v, self._w
        k1 = self._rates(q, th, v, w)
        a = 0.5 * h
        k2 = self._rates(q + a * k1[0], th + a * k1[1], v + a * k1[2], w + a * k1[3])
        k3 = self._rates(q + a * k2[0], th + a * k2[1], v + a * k2[2], w + a * k2[3])
        k4 = self._rates(q + h * k3[0], th + h * k3[1], v + h * k3[2], w + h * k3[3])
        s = h / 6.0
        for x, i in ((q, 0), (th, 1), (v, 2), (w, 3)):
            x += s * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])

    def substeps(self, dt: float) -> int:
        """RK4 substeps per step of dt [s] (each at most `max_substep`)."""
        return max(1, math.ceil(dt / self.max_substep - 1e-9))

    def step(self, dt: float, torque: np.ndarray, pzt_voltage: np.ndarray | None = None,
             wrenches: Sequence[Wrench] = ()) -> None:
        self.step_n(dt, 1, torque, pzt_voltage, wrenches)

    def step_n(self, dt: float, n: int, torque: np.ndarray,
               pzt_voltage: np.ndarray | None = None, wrenches: Sequence[Wrench] = ()) -> None:
        """n steps of dt [s] with the inputs held; each is `substeps(dt)` RK4 steps."""
        if not (dt > 0 and math.isfinite(dt)):
            raise PlantInputError(f'dt = {dt!r}: expected a finite step > 0 [s]')
        self._inputs(torque, pzt_voltage, wrenches)
        m = self.substeps(dt)
        h = dt / m
        for _ in range(int(n)):
            for _ in range(m):
                self._rk4(h)
            self.t += dt
        self._check()

    def _check(self) -> None:
        s = float(self._q.sum() + self._th.sum() + self._v.sum() + self._w.sum())
        if not math.isfinite(s):
            self._failure = (f'{self.name}: integration diverged at t = {self.t:.6g} s: a '
                             f'joint angle or rate is not finite')
            raise PlantDivergedError(self._failure)
        e = self.energy()
        if e > self.energy_bound:
            self._failure = (f'{self.name}: integration diverged at t = {self.t:.6g} s: '
                             f'energy {e:.3g} J exceeds the bound {self.energy_bound:.3g} J')
            raise PlantDivergedError(self._failure)

    # ------------------------------------------------------------ outputs
    def joint_positions(self) -> np.ndarray:
        """Motor angles θ [rad] at the link side of the gear."""
        return self._th.copy()

    def joint_velocities(self) -> np.ndarray:
        return self._w.copy()

    def link_positions(self) -> np.ndarray:
        """Link angles q [rad]."""
        return self._q.copy()

    def link_velocities(self) -> np.ndarray:
        return self._v.copy()

    def spring_torque(self) -> np.ndarray:
        """τ_s = K (θ − q) + D (θ̇ − q̇) [N·m] each joint passes to its link now."""
        return self.dyn.spring_torque(self._q, self._th, self._v, self._w)

    def applied_torque(self) -> np.ndarray:
        """Motor torque of the last step, clipped at the torque limits [N·m]."""
        return self._tau.copy()

    def strain(self) -> np.ndarray:
        return np.zeros(0)

    def _link_acceleration(self) -> np.ndarray:
        return self._rates(self._q, self._th, self._v, self._w)[2]

    def imu(self) -> tuple[np.ndarray, np.ndarray]:
        """(specific force a − g [m/s²], angular velocity [rad/s]) of the IMU frame, both
        in that frame (pinocchio frame kinematics; zeros without an IMU)."""
        if self._accel_fid < 0:
            return np.zeros(3), np.zeros(3)
        m, d, fid = self.model, self._odata, self._accel_fid
        pin.forwardKinematics(m, d, self._q, self._v, self._link_acceleration())
        acc = pin.getFrameClassicalAcceleration(m, d, fid, pin.LOCAL).linear
        omega = pin.getFrameVelocity(m, d, fid, pin.LOCAL).angular
        R = pin.updateFramePlacement(m, d, fid).rotation
        return acc - R.T @ self._g, np.array(omega)

    def tip_acceleration(self) -> np.ndarray:
        """Specific force at the flange IMU in its frame [m/s²]."""
        return self.imu()[0]

    def energy(self) -> float:
        """Kinetic (links and rotors) + gravity + spring energy [J]."""
        return self.dyn.energy(self._q, self._th, self._v, self._w)

    def arm_polylines(self, exaggeration: float = 1.0) -> list[np.ndarray]:
        """The links at θ + exaggeration · (q − θ)."""
        x = self._th + float(exaggeration) * (self._q - self._th)
        d = self._odata
        pin.forwardKinematics(self.model, d, x)
        return [np.array([(d.oMi[j] * pl).translation
                          for j, pl in self.dyn.arm.link_points[lk]])
                for lk in self.link_names]

    def _theta(self, q: Sequence[float] | None) -> np.ndarray:
        return self._th.copy() if q is None else finite_vector('q', q, self.n_joints)

    def natural_frequencies(self, q: Sequence[float] | None = None) -> np.ndarray:
        """Coupled joint modes [Hz] with the motors locked at q (links at rest there)."""
        return self.linearize(q).clamped_modes()[0]

    def linearize(self, q: Sequence[float] | None = None) -> LinearModel:
        """About the motors at q, links at their static rest, at rest: z = [θ; η]
        (models/elastic_joint.py), B = [I; 0]; accelerometer: f = Rᵀ(a − g) with the link
        angles θ + η ⇒ δf = J_lin [I I] δz̈ − [Rᵀg]× J_ang [I I] δz (LOCAL Jacobians)."""
        th = self._theta(q)
        ql = self.dyn.link_rest(th)
        M, D, K = self.dyn.linear_matrices(ql)
        n = self.n_joints
        B = np.zeros((2 * n, n))
        B[:n] = np.eye(n)
        Ca, Cd = np.zeros((3, 2 * n)), np.zeros((3, 2 * n))
        if self._accel_fid >= 0:
            m, d = self.model, self._odata
            J = pin.computeFrameJacobian(m, d, ql, self._accel_fid, pin.LOCAL)
            R = pin.updateFramePlacement(m, d, self._accel_fid).rotation
            Ca = np.hstack([J[:3], J[:3]])
            Cd = np.hstack([-_skew(R.T @ self._g) @ J[3:]] * 2)
        return LinearModel(q=th, n_joints=n, M=M, D=D, K=K, B=B,
                           C_strain=np.zeros((0, 2 * n)), C_accel_acc=Ca, C_accel_disp=Cd,
                           elastic_names=self.elastic_names, gauge_names=())

    def kinematics(self) -> Chain:
        return kinematic_chain(self.spec.arm)

    @property
    def elastic_names(self) -> tuple[str, ...]:
        return tuple(f'{j}_deflection' for j in self.joint_names)

    def urdf(self) -> str:
        lim = {j.name: (*j.position_limits, j.velocity_limit, j.actuator.torque_limit)
               for j in self.spec.arm.joints}
        return arm_urdf(self.dyn.arm, lim, link_shapes(self.spec.arm))

    def link_frames(self) -> list[FrameTransform]:
        """Every link in its parent at the link angles q."""
        return frames.moving_frames(self.dyn.arm, self._odata, self._q)

    def fixed_frames(self) -> list[FrameTransform]:
        return frames.fixed_frames(self.dyn.arm)

    def description_joint_state(self) -> tuple[tuple[str, ...], np.ndarray, np.ndarray]:
        """The URDF's joints at the link angles q (what the links do)."""
        return self.joint_names, self._q.copy(), self._v.copy()

    # ------------------------------------------------------------ capabilities
    def gravity_torque(self, q: Sequence[float] | None = None) -> np.ndarray:
        """Motor torques [N·m] holding the arm at rest with the motors at q: g(q_link)
        with K (θ − q_link) = g(q_link)."""
        return self.dyn.gravity(self.dyn.link_rest(self._theta(q)))

    def elastic_rest(self, q: Sequence[float] | None = None) -> np.ndarray:
        """Joint deflections η = q_link − θ [rad] at rest with the motors at q."""
        th = self._theta(q)
        return self.dyn.link_rest(th) - th

    def closed_form_frequencies(self, n: int = 3) -> np.ndarray:
        """The n lowest single-joint estimates √(K_j / M_jj) / 2π [Hz] at q = 0."""
        z = np.zeros(self.n_joints)
        return np.sort(self.dyn.modes(self.dyn.link_rest(z)).single_locked)[:n]

    def pose_frequencies(self) -> tuple[PoseModes, ...]:
        """A PoseModes per named pose of the robot file (motors at the pose, links at rest),
        `test` on the robot file's test_pose."""
        out = []
        for name, th in self.spec.poses.items():
            pm = self.dyn.modes(self.dyn.link_rest(th), name, name == self.spec.test_pose)
            out.append(PoseModes(name, th.copy(), pm.locked, pm.free, pm.single_locked,
                                 pm.single_free, pm.test))
        return tuple(out)

    @property
    def internal_step(self) -> float:
        """The robot file's step h [s] (RK4 substeps inside as needed)."""
        return self.h

    @property
    def n_report(self) -> int:
        """One coupled mode per joint."""
        return self.n_joints


def build(fields: Fields, path: Path, seed: int = 0) -> ElasticJointPlant:
    """The plant of a ``model: elastic_joint`` robot file (registry entry point); raises
    ConfigError naming the bad field."""
    return ElasticJointPlant(parse_elastic_joint(fields), seed)
