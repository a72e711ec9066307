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
from flexarm_nodes.control.lqr import COSTS
from flexarm_nodes.control.lqr_hybrid import LqrHybrid
from flexarm_nodes.control.pi import ANTI_WINDUP, PIVelocityLoop, gains_from_bandwidth
from flexarm_nodes.control.pzt_velocity import PztVelocityFeedback
from flexarm_nodes.control.strain_feedback import StrainFeedback
from flexarm_nodes.control.velocity_loop import LoopSettings, VelocityController
from flexarm_nodes.estimation.estimator import EstimatorSettings, build_discrete_model
from flexarm_nodes.models.linear import LinearModel
from flexarm_nodes.parameters import param, positive_entries

DEFAULT_VELOCITY_MAX = 10.0      # [rad/s] when neither the settings nor the robot give one
DEFAULT_ACCELERATION_MAX = 80.0  # [rad/s²]


@dataclass(frozen=True)
class PiSettings:
    """PI loop: gains from `bandwidth_hz`/`damping` and the joint inertia unless kp/ki are
    given (one value per joint or one for all); torque limit [N·m] (empty: the actuator's)."""

    bandwidth_hz: float = field(default=8.0, metadata=param(
        'PI closed-loop bandwidth used when kp/ki are empty (k_p = 2ζωJ, k_i = ω²J with the '
        'joint inertia J)', 'Hz', low=0.01, high=200.0))
    damping: float = field(default=1.0, metadata=param(
        'damping ratio ζ of the PI + inertia poles', '', low=0.1, high=5.0, name='pi_damping'))
    kp: tuple[float, ...] = field(default=(), metadata=param(
        'proportional gains per joint (empty = from bandwidth_hz)', 'N·m·s/rad', low=0.0))
    ki: tuple[float, ...] = field(default=(), metadata=param(
        'integral gains per joint (empty = from bandwidth_hz)', 'N·m/rad', low=0.0))
    torque_limit: tuple[float, ...] = field(default=(), metadata=param(
        'torque limit per joint (empty = the actuator limit)', 'N·m', low=0.0))
    anti_windup: str = field(default='back_calculation', metadata=param(
        'integrator anti-windup', choices=ANTI_WINDUP, read_only=True))


@dataclass(frozen=True)
class LimitSettings:
    """Joint limits; empty position limits: the robot's (unbounded if it gives none); empty
    velocity limits: the robot's, else DEFAULT_VELOCITY_MAX."""

    position_min: tuple[float, ...] = field(default=(), metadata=param(
        "lower joint limits (empty = the robot's)", 'rad'))
    position_max: tuple[float, ...] = field(default=(), metadata=param(
        "upper joint limits (empty = the robot's)", 'rad'))
    velocity_max: tuple[float, ...] = field(default=(), metadata=param(
        f"joint velocity limits (empty = the robot's, else {DEFAULT_VELOCITY_MAX:g})",
        'rad/s', low=0.0))
    acceleration_max: tuple[float, ...] = field(default=(DEFAULT_ACCELERATION_MAX,), metadata=param(
        'joint acceleration limits for μ (one value or one per joint)', 'rad/s²',
        check=positive_entries))


@dataclass(frozen=True)
class LawSettings:
    """Damping law name and its parameters (units: strain gains rad/s/µε, PZT gains
    V·s/µε, voltages V, cutoffs Hz). lqr_cost: the state the LQR weight acts on with an
    input delay ('delay_free': z, 'predicted': x̂_{k+h}; see control/lqr.py)."""

    law: str = field(default='off', metadata=param('damping law', choices=LAWS))
    strain_gains: tuple[float, ...] = field(default=(), metadata=param(
        'strain_feedback gains k_ji, row-major n_joints x n_gauges (empty = zeros)',
        'rad/s/µε'))
    highpass_hz: float = field(default=0.2, metadata=param(
        'strain_feedback high-pass cutoff (removes the static strain offset)', 'Hz', low=0.0,
        high=50.0))
    static_strain: bool = field(default=True, metadata=param(
        "strain_feedback: subtract the model's static strain at the measured configuration "
        'before the high-pass (robots whose model gives it)'))
    strain_gain_schedule: bool = field(default=True, metadata=param(
        "strain_feedback: scale each gain k_ji by the sign of the model's joint-to-gauge "
        'coupling at the measured configuration relative to strain_gain_pose, fading to 0 '
        'where the coupling vanishes (a fixed gain turns into positive feedback where the '
        'coupling flips)'))
    strain_gain_pose: tuple[float, ...] = field(default=(), metadata=param(
        'strain_feedback: the configuration the gains were tuned at (empty = all joints 0)',
        'rad'))
    strain_gain_taper: float = field(default=0.2, metadata=param(
        'strain_feedback: coupling (fraction of its value at strain_gain_pose) below which '
        'the scheduled gain fades linearly to 0', '', low=0.01, high=1.0))
    pzt_gains: tuple[float, ...] = field(default=(), metadata=param(
        'pzt_velocity gains k, row-major n_pzt x n_gauges (V = −k·strain rate; empty = '
        'zeros)', 'V·s/µε'))
    derivative_cutoff_hz: float = field(default=200.0, metadata=param(
        'pzt_velocity differentiator cutoff', 'Hz', low=0.1, high=1e4))
    voltage_limit: float = field(default=150.0, metadata=param(
        'PZT voltage saturation', 'V', low=0.1, high=1e4))
    lqr_q0: float = field(default=1e8, metadata=param(
        'lqr_hybrid state weight Q = Q0·I', '', low=1e-12, high=1e16))
    lqr_r: float = field(default=1.0, metadata=param(
        'lqr_hybrid input weight R = r·I', '1/V²', low=1e-12, high=1e12))
    lqr_delay_steps: int = field(default=0, metadata=param(
        'lqr_hybrid input delay h (design on the delay-free model)', 'samples', low=0,
        high=100, read_only=True))
    lqr_apply_delay: bool = field(default=True, metadata=param(
        'hold computed voltages h samples before publishing (false: the plant has the delay)',
        read_only=True))
    lqr_cost: str = field(default='delay_free', metadata=param(
        'lqr_hybrid with a delay: Q weights the delay-free state z (delay_free) or the '
        'predicted state x(k+h) = Φ^h z (predicted)', choices=COSTS))
    feedforward: bool = field(default=True, metadata=param(
        'lqr_hybrid Moore–Penrose disturbance feed-forward'))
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


def build_limits(n: int, s: LimitSettings, robot_position: np.ndarray | None = None,
                 robot_velocity: np.ndarray | None = None) -> JointLimits:
    """Joint limits from `s`; an empty setting takes the robot's (`robot_position` (n, 2),
    `robot_velocity` (n,), ±inf/inf where it gives none), velocity else
    DEFAULT_VELOCITY_MAX."""
    pos = np.tile([-np.inf, np.inf], (n, 1)) if robot_position is None else \
        np.asarray(robot_position, dtype=float)
    vel = np.full(n, DEFAULT_VELOCITY_MAX) if robot_velocity is None else np.where(
        np.isfinite(robot_velocity), robot_velocity, DEFAULT_VELOCITY_MAX)
    return JointLimits.build(n, _per_joint(s.position_min or pos[:, 0], n, -np.inf,
                                           'position_min'),
                             _per_joint(s.position_max or pos[:, 1], n, np.inf, 'position_max'),
                             _per_joint(s.velocity_max or vel, n, DEFAULT_VELOCITY_MAX,
                                        'velocity_max'),
                             _per_joint(s.acceleration_max, n, DEFAULT_ACCELERATION_MAX,
                                        'acceleration_max'))


def build_controller(joint_names, inertia, actuator_limits, pi: PiSettings,
                     limits: LimitSettings, *,
                     reference_timeout: float = LoopSettings.reference_timeout,
                     damping_timeout: float = LoopSettings.damping_timeout,
                     k_pos: float = LoopSettings.k_pos) -> VelocityController:
    n = len(joint_names)
    return VelocityController(joint_names, build_pi(np.asarray(inertia, float),
                                                    np.asarray(actuator_limits, float), pi),
                              build_limits(n, limits), reference_timeout=reference_timeout,
                              damping_timeout=damping_timeout, k_pos=k_pos)


def build_law(s: LawSettings, lm: LinearModel, n_gauges: int,
              static_strain=None, coupling=None) -> DampingLaw:
    """The damping law named by s.law for a robot with this linear model; `static_strain`
    (q -> ε_s(q) [µε], optional) is what strain_feedback removes before its high-pass, and
    `coupling` (q -> S(q), optional: configuration_model.strain_coupling_model) schedules its
    gains when s.strain_gain_schedule."""
    nj = lm.n_joints
    npzt = lm.B.shape[1] - nj
    if s.law not in LAWS:
        raise ControlConfigError(f'law = {s.law!r}: expected one of ' + ', '.join(LAWS))
    if s.law == 'off':
        return OffLaw(nj, npzt)
    if s.law == 'strain_feedback':
        gains = s.strain_gains if len(s.strain_gains) else np.zeros(nj * n_gauges)
        return StrainFeedback(gains, nj, n_gauges, npzt, s.highpass_hz,
                              static_strain if s.static_strain else None,
                              coupling if s.strain_gain_schedule else None,
                              s.strain_gain_pose, s.strain_gain_taper)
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
