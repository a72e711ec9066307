"""Physical joint limits shared by every plant: hard stops and the motor's torque–speed line.

Pure, ROS-free functions over per-joint numpy arrays; time and dt never enter (a plant
evaluates them once per internal step from the state at the start of the step and holds
the result over the step, like any other input).

Motor (per joint, torque after the gear, joint speed ω):

    τ_c = clip(τ_cmd, −τ_max, τ_max)
    τ_m = sign(τ_c) · min(|τ_c|, τ_max · max(0, 1 − |ω| / ω_0))   if τ_c · ω > 0 (driving)
    τ_m = τ_c                                                      otherwise (braking / at rest)

the linear torque–speed curve of a DC motor (stall torque τ_max, no-load speed ω_0): torque
that drives the joint in its direction of motion falls linearly to 0 at ω_0 (and stays 0
beyond it), torque that opposes the motion keeps the full limit.

Hard stop (per joint, spring–damper contact while penetrating, penetration p > 0):

    upper (q > q_max, p = q − q_max):   τ_s = min(0, −k p − d q̇)
    lower (q < q_min, p = q_min − q):   τ_s = max(0, +k p − d q̇)
    inside [q_min, q_max]:              τ_s = 0

The clip keeps the damping from pulling a joint that is leaving the stop back into it (no
sticky contact): the contact torque only ever pushes out of the stop. The contact acts
like an oscillator of frequency f_c = √(k / J) / 2π on a joint of inertia J; a plant that
evaluates it once per internal step h must keep f_c well below the Nyquist rate 1 / (2h)
(:func:`stop_contact_frequency`, :func:`stiffness_for_contact_frequency`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np

from flexarm_nodes.errors import ConfigError


@dataclass(frozen=True)
class PhysicalLimits:
    """Per-joint physical limits (arrays of length n_joints, read-only).

    position_min / position_max [rad]: hard stops (−inf / +inf: none);
    stop_stiffness [N·m/rad]: contact stiffness of the stops (> 0 where a stop exists);
    stop_damping [N·m·s/rad]: contact damping, acting only while penetrating;
    no_load_speed [rad/s]: joint speed at which the motor torque falls to 0 (inf: none);
    torque_limit [N·m]: actuator stall/peak torque at the joint (inf: none).
    """

    position_min: np.ndarray    # [rad] hard stop (−inf: none)
    position_max: np.ndarray    # [rad] (+inf: none)
    stop_stiffness: np.ndarray  # [N·m/rad] contact stiffness of the stop
    stop_damping: np.ndarray    # [N·m·s/rad] contact damping (acts only while penetrating)
    no_load_speed: np.ndarray   # [rad/s] joint speed where motor torque falls to 0 (inf: none)
    torque_limit: np.ndarray    # [N·m] actuator stall/peak torque at the joint

    @classmethod
    def build(cls, n: int, **per_joint_or_scalar) -> PhysicalLimits:
        """Limits for n joints from scalars (same for every joint) or length-n sequences.

        Omitted fields mean "no limit": position_min −inf, position_max +inf,
        stop_stiffness 0, stop_damping 0, no_load_speed inf, torque_limit inf.
        Raises ConfigError (one line naming the field, the joint index and the accepted
        range) for an unknown field, a wrong length, NaN, a stop without positive finite
        stiffness, position_min >= position_max, negative damping, a non-positive
        no-load speed or torque limit.
        """
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
            raise ConfigError(f'physical limits: n = {n!r}: expected an integer >= 1 '
                              f'(number of joints)')
        n = int(n)
        names = [f.name for f in fields(cls)]
        unknown = sorted(set(per_joint_or_scalar) - set(names))
        if unknown:
            raise ConfigError(f'physical limits: unknown field {unknown[0]!r}; fields: '
                              f'{", ".join(names)}')
        defaults = {'position_min': -math.inf, 'position_max': math.inf,
                    'stop_stiffness': 0.0, 'stop_damping': 0.0,
                    'no_load_speed': math.inf, 'torque_limit': math.inf}
        arr = {}
        for name in names:
            v = per_joint_or_scalar.get(name)
            arr[name] = _per_joint(name, defaults[name] if v is None else v, n)
        lo, hi = arr['position_min'], arr['position_max']
        k, d = arr['stop_stiffness'], arr['stop_damping']
        for i in range(n):
            if lo[i] == math.inf:
                raise ConfigError(f'physical limits: position_min[{i}] = inf: expected a '
                                  f'finite angle [rad] or -inf (no stop)')
            if hi[i] == -math.inf:
                raise ConfigError(f'physical limits: position_max[{i}] = -inf: expected a '
                                  f'finite angle [rad] or inf (no stop)')
            if not lo[i] < hi[i]:
                raise ConfigError(f'physical limits: position_min[{i}] = {lo[i]:g} >= '
                                  f'position_max[{i}] = {hi[i]:g}: expected min < max [rad]')
            if not (0.0 <= k[i] < math.inf):
                raise ConfigError(f'physical limits: stop_stiffness[{i}] = {k[i]:g}: expected '
                                  f'a finite value >= 0 [N·m/rad]')
            if (math.isfinite(lo[i]) or math.isfinite(hi[i])) and not k[i] > 0.0:
                raise ConfigError(f'physical limits: stop_stiffness[{i}] = {k[i]:g}: joint {i} '
                                  f'has a position stop, expected a finite value > 0 '
                                  f'[N·m/rad]')
            if not (0.0 <= d[i] < math.inf):
                raise ConfigError(f'physical limits: stop_damping[{i}] = {d[i]:g}: expected a '
                                  f'finite value >= 0 [N·m·s/rad]')
            for name, unit in (('no_load_speed', 'rad/s'), ('torque_limit', 'N·m')):
                x = arr[name][i]
                if not x > 0.0:
                    raise ConfigError(f'physical limits: {name}[{i}] = {x:g}: expected a '
                                      f'value > 0 (inf: none) [{unit}]')
        for a in arr.values():
            a.flags.writeable = False
        return cls(**arr)

    @classmethod
    def none(cls, n: int) -> PhysicalLimits:
        """No stops, no torque–speed curve, no torque limit (n joints)."""
        return cls.build(n)

    @property
    def n_joints(self) -> int:
        return int(self.torque_limit.shape[0])

    @property
    def has_stops(self) -> bool:
        """True if any joint has a finite position stop."""
        return bool(np.any(np.isfinite(self.position_min) | np.isfinite(self.position_max)))

    @property
    def has_speed_limit(self) -> bool:
        """True if any joint's motor has a finite no-load speed."""
        return bool(np.any(np.isfinite(self.no_load_speed)))


def _per_joint(name: str, value, n: int) -> np.ndarray:
    try:
        a = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise ConfigError(f'physical limits: {name} = {value!r}: expected a number or '
                          f'{n} numbers') from None
    if a.ndim == 0:
        a = np.full(n, float(a))
    elif a.shape != (n,):
        raise ConfigError(f'physical limits: {name} = {a.tolist()}: expected a number or '
                          f'{n} numbers (one per joint)')
    bad = np.flatnonzero(np.isnan(a))
    if bad.size:
        raise ConfigError(f'physical limits: {name}[{int(bad[0])}] = nan: expected a number')
    return a


def motor_torque(tau_cmd, omega, lim: PhysicalLimits) -> np.ndarray:
    """Motor torque at the joint [N·m] for command tau_cmd [N·m] at joint speed omega [rad/s].

    Clipped to ±torque_limit, then the torque–speed line (module docstring): a torque
    driving the joint in its direction of motion is bounded by
    torque_limit · max(0, 1 − |ω| / no_load_speed); braking torque keeps the full limit.
    """
    tau = np.clip(np.asarray(tau_cmd, dtype=float), -lim.torque_limit, lim.torque_limit)
    w = np.asarray(omega, dtype=float)
    frac = np.clip(1.0 - np.abs(w) / lim.no_load_speed, 0.0, 1.0)
    bound = np.where(frac > 0.0, lim.torque_limit * np.where(frac > 0.0, frac, 1.0), 0.0)
    driving = tau * w > 0.0
    return np.where(driving, np.sign(tau) * np.minimum(np.abs(tau), bound), tau)


def stop_torque(q, v, lim: PhysicalLimits) -> np.ndarray:
    """Contact torque of the hard stops [N·m] at joint position q [rad], velocity v [rad/s].

    −k (q − q_max) − d v while q > q_max, +k (q_min − q) − d v while q < q_min, 0 inside;
    clipped so it never pushes the joint further into the stop (module docstring).
    """
    q = np.asarray(q, dtype=float)
    v = np.asarray(v, dtype=float)
    k, d = lim.stop_stiffness, lim.stop_damping
    p_hi = np.maximum(q - lim.position_max, 0.0)
    p_lo = np.maximum(lim.position_min - q, 0.0)
    upper = np.minimum(0.0, -k * p_hi - d * v)
    lower = np.maximum(0.0, k * p_lo - d * v)
    return np.where(p_hi > 0.0, upper, np.where(p_lo > 0.0, lower, 0.0))


def motor_torque_scalar(tau: float, omega: float, torque_limit: float,
                        no_load_speed: float) -> float:
    """:func:`motor_torque` for one joint, on floats (for per-step loops)."""
    tau = torque_limit if tau > torque_limit else (-torque_limit if tau < -torque_limit
                                                   else tau)
    if tau * omega > 0.0:
        frac = 1.0 - abs(omega) / no_load_speed
        if frac <= 0.0:
            return 0.0
        bound = torque_limit * frac
        if abs(tau) > bound:
            return bound if tau > 0.0 else -bound
    return tau


def stop_torque_scalar(q: float, v: float, position_min: float, position_max: float,
                       stiffness: float, damping: float) -> float:
    """:func:`stop_torque` for one joint, on floats (for per-step loops)."""
    if q > position_max:
        t = -stiffness * (q - position_max) - damping * v
        return t if t < 0.0 else 0.0
    if q < position_min:
        t = stiffness * (position_min - q) - damping * v
        return t if t > 0.0 else 0.0
    return 0.0


def stop_energy(q, lim: PhysicalLimits) -> float:
    """Elastic energy stored in the stop contacts [J]: Σ ½ k p² over penetrating joints."""
    q = np.asarray(q, dtype=float)
    p = np.maximum(q - lim.position_max, 0.0) + np.maximum(lim.position_min - q, 0.0)
    return float(0.5 * np.sum(lim.stop_stiffness * p * p))


def stop_contact_frequency(stiffness, inertia) -> np.ndarray:
    """Contact frequency f_c = √(k / J) / 2π [Hz] of a stop of stiffness k [N·m/rad] on a
    joint of inertia J [kg·m²]."""
    return np.sqrt(np.asarray(stiffness, dtype=float) / np.asarray(inertia, dtype=float)) \
        / (2.0 * math.pi)


def stiffness_for_contact_frequency(f_contact, inertia) -> np.ndarray:
    """Stop stiffness k = J (2π f_c)² [N·m/rad] giving contact frequency f_c [Hz] on a joint
    of inertia J [kg·m²]."""
    return np.asarray(inertia, dtype=float) * (2.0 * math.pi * np.asarray(f_contact,
                                                                          dtype=float)) ** 2
