"""Assembling the cascade cores from settings: the PI loop with the robot's inertia and
limits, the damping law by name, the estimator. Shared by the nodes' set-up, the in-process
closed-loop runner and the tuning command, so they all build the same controllers.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from flexarm_nodes.control.damping import LAWS, DampingLaw, OffLaw
from flexarm_nodes.control.errors import ControlConfigError
from flexarm_nodes.control.limits import JointLimits
from flexarm_nodes.control.lqr_hybrid import LqrHybrid
from flexarm_nodes.control.pi import PIVelocityLoop, gains_from_bandwidth
from flexarm_nodes.control.pzt_velocity import PztVelocityFeedback
from flexarm_nodes.control.strain_feedback import StrainFeedback
from flexarm_nodes.control.velocity_loop import VelocityController
from flexarm_nodes.estimation.estimator import EstimatorSettings, build_discrete_model
from flexarm_nodes.models.linear import LinearModel


@dataclass(frozen=True)
class PiSettings:
    """PI loop: gains from `bandwidth_hz`/`damping` and the joint inertia unless kp/ki are
    given (one value per joint or one for all); torque limit [N·m] (inf: the actuator's)."""

    bandwidth_hz: float = 8.0
    damping: float = 1.0
    kp: tuple[float, ...] = ()
    ki: tuple[float, ...] = ()
    torque_limit: tuple[float, ...] = ()
    anti_windup: str = 'back_calculation'


@dataclass(frozen=True)
class LimitSettings:
    """Joint limits (empty: unbounded position, the defaults below for rates)."""

    position_min: tuple[float, ...] = ()
    position_max: tuple[float, ...] = ()
    velocity_max: tuple[float, ...] = (10.0,)
    acceleration_max: tuple[float, ...] = (100.0,)


@dataclass(frozen=True)
class LawSettings:
    """Damping law name and its parameters (units: strain gains rad/s/µε, PZT gains
    V·s/µε, voltages V, cutoffs Hz). lqr_cost: the state the LQR weight acts on with an
    input delay ('delay_free': z, 'predicted': x̂_{k+h}; see control/lqr.py)."""

    law: str = 'off'
    strain_gains: tuple[float, ...] = ()
    highpass_hz: float = 0.2
    pzt_gains: tuple[float, ...] = ()
    derivative_cutoff_hz: float = 50.0
    voltage_limit: float = 150.0
    lqr_q0: float = 1e8
    lqr_r: float = 1.0
    lqr_delay_steps: int = 0
    lqr_apply_delay: bool = True
    lqr_cost: str = 'delay_free'
    feedforward: bool = True
    estimator: EstimatorSettings = field(default_factory=EstimatorSettings)


def _per_joint(values, n: int, default, what: str) -> np.ndarray:
    a = np.asarray(values if len(values) else [default], dtype=float).reshape(-1)
    if a.size == 1:
        a = np.full(n, float(a[0]))
    if a.size != n:
        raise ControlConfigError(f'{what}: expected {n} values (one per joint) or one, got '
                                 f'{a.size}')
    return a


def build_pi(inertia: np.ndarray, actuator_limits: np.ndarray, s: PiSettings) -> PIVelocityLoop:
    n = len(inertia)
    kp0, ki0 = gains_from_bandwidth(inertia, s.bandwidth_hz, s.damping)
    kp = _per_joint(s.kp, n, np.nan, 'kp') if len(s.kp) else kp0
    ki = _per_joint(s.ki, n, np.nan, 'ki') if len(s.ki) else ki0
    lim = _per_joint(s.torque_limit, n, np.inf, 'torque_limit') if len(s.torque_limit) \
        else np.asarray(actuator_limits, dtype=float)
    lim = np.minimum(lim, actuator_limits)
    lim = np.where(np.isfinite(lim), lim, 1e6)
    return PIVelocityLoop(kp, ki, lim, anti_windup=s.anti_windup)


def build_limits(n: int, s: LimitSettings) -> JointLimits:
    return JointLimits.build(n, _per_joint(s.position_min, n, -np.inf, 'position_min'),
                             _per_joint(s.position_max, n, np.inf, 'position_max'),
                             _per_joint(s.velocity_max, n, 10.0, 'velocity_max'),
                             _per_joint(s.acceleration_max, n, 100.0, 'acceleration_max'))


def build_controller(joint_names, inertia, actuator_limits, pi: PiSettings,
                     limits: LimitSettings, *, reference_timeout: float = 0.5,
                     damping_timeout: float = 0.02, k_pos: float = 5.0) -> VelocityController:
    n = len(joint_names)
    return VelocityController(joint_names, build_pi(np.asarray(inertia, float),
                                                    np.asarray(actuator_limits, float), pi),
                              build_limits(n, limits), reference_timeout=reference_timeout,
                              damping_timeout=damping_timeout, k_pos=k_pos)


def build_law(s: LawSettings, lm: LinearModel, n_gauges: int) -> DampingLaw:
    """The damping law named by s.law for a robot with this linear model."""
    nj = lm.n_joints
    npzt = lm.B.shape[1] - nj
    if s.law not in LAWS:
        raise ControlConfigError(f'law = {s.law!r}: expected one of ' + ', '.join(LAWS))
    if s.law == 'off':
        return OffLaw(nj, npzt)
    if s.law == 'strain_feedback':
        gains = s.strain_gains if len(s.strain_gains) else np.zeros(nj * n_gauges)
        return StrainFeedback(gains, nj, n_gauges, npzt, s.highpass_hz)
    if s.law == 'pzt_velocity':
        if npzt == 0:
            raise ControlConfigError('law pzt_velocity: this robot has no PZT actuator')
        gains = s.pzt_gains if len(s.pzt_gains) else np.zeros(npzt * n_gauges)
        return PztVelocityFeedback(gains, npzt, n_gauges, nj, s.voltage_limit,
                                   s.derivative_cutoff_hz)
    dm = build_discrete_model(lm, s.estimator)
    return LqrHybrid(dm, nj, q0=s.lqr_q0, r=s.lqr_r, h=s.lqr_delay_steps,
                     feedforward=s.feedforward, voltage_limit=s.voltage_limit,
                     apply_delay=s.lqr_apply_delay, cost=s.lqr_cost)
