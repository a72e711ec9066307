"""Simulation settings and the sample grid (integer nanoseconds, so stamps never drift).

Sensor sample k is taken at t_k = k·T with T = round(1e9 / sensor_rate) ns. Between samples
the plant is integrated with n_sub fixed internal steps of dt = T / n_sub, where
n_sub = ceil(internal_rate · T), so the internal rate is at least `internal_rate` and every
sensor sample falls exactly on an internal step.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from flexarm_nodes.parameters import param
from flexarm_nodes.sim.errors import SimConfigError

NS_PER_S = 1_000_000_000
MIN_INTERNAL_RATE = 2000.0
STALE_BEHAVIORS = ('brake', 'zero_torque')


@dataclass(frozen=True)
class SimConfig:
    """Settings of one simulation run.

    internal_rate: minimum integration rate [Hz], >= 2000.
    sensor_rate: sensor sample rate [Hz], (0, internal_rate].
    command_timeout: a command older than this is stale [s]; 0 disables the watchdog.
    stale_behavior: 'brake' (decelerate the joints to rest within the torque limit) or
        'zero_torque'. Stale PZT voltages always become 0 V.
    brake_bandwidth: bandwidth of the brake law [Hz] (see :mod:`.safety`).
    disturbance_duration: length of a disturbance pulse [s].
    seed: seed of the sensor noise generators (same seed → same run).
    """

    internal_rate: float = field(default=MIN_INTERNAL_RATE, metadata=param(
        'minimum fixed integration rate', 'Hz', low=MIN_INTERNAL_RATE, high=1e6,
        read_only=True))
    sensor_rate: float = field(default=500.0, metadata=param(
        'sensor sample rate (joint_states, strain, tip_accel)', 'Hz', low=1.0, high=10000.0,
        read_only=True))
    command_timeout: float = field(default=0.1, metadata=param(
        'a motor_effort/pzt_voltage command older than this is stale (0 = watchdog off)',
        's', low=0.0, high=60.0, read_only=True))
    stale_behavior: str = field(default='brake', metadata=param(
        'safe behaviour on stale torque commands: brake = decelerate the joints to rest '
        'within the torque limit, zero_torque', choices=STALE_BEHAVIORS, read_only=True))
    brake_bandwidth: float = field(default=2.0, metadata=param(
        'bandwidth of the velocity-to-zero brake law', 'Hz', low=0.1, high=50.0,
        read_only=True))
    disturbance_duration: float = field(default=0.05, metadata=param(
        'duration of a disturbance pulse', 's', low=1e-4, high=10.0, read_only=True))
    seed: int = field(default=0, metadata=param(
        'seed of the sensor noise generators', '', low=0, high=2**31 - 1, read_only=True))

    def __post_init__(self) -> None:
        def bad(name: str, why: str) -> SimConfigError:
            return SimConfigError(f'{name} = {getattr(self, name)!r}: {why}')

        for name in ('internal_rate', 'sensor_rate', 'command_timeout', 'brake_bandwidth',
                     'disturbance_duration'):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise bad(name, 'expected a finite number')
        if self.internal_rate < MIN_INTERNAL_RATE or self.internal_rate > 1e6:
            raise bad('internal_rate', f'must be in [{MIN_INTERNAL_RATE:g}, 1e6] Hz')
        if not 0 < self.sensor_rate <= self.internal_rate:
            raise bad('sensor_rate', f'must be in (0, internal_rate = {self.internal_rate:g}] Hz')
        if self.command_timeout < 0:
            raise bad('command_timeout', 'must be >= 0 s (0 = off)')
        if self.stale_behavior not in STALE_BEHAVIORS:
            raise bad('stale_behavior', f'expected one of {", ".join(STALE_BEHAVIORS)}')
        if self.brake_bandwidth <= 0:
            raise bad('brake_bandwidth', 'must be > 0 Hz')
        if self.disturbance_duration <= 0:
            raise bad('disturbance_duration', 'must be > 0 s')
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise bad('seed', 'expected an integer >= 0')

    @property
    def period_ns(self) -> int:
        """Sensor period T [ns]."""
        return max(1, int(round(NS_PER_S / self.sensor_rate)))

    @property
    def period(self) -> float:
        """Sensor period T [s]."""
        return self.period_ns / NS_PER_S

    @property
    def substeps(self) -> int:
        """Internal steps per sensor period, n_sub = ceil(internal_rate · T)."""
        return max(1, math.ceil(self.internal_rate * self.period - 1e-9))

    @property
    def internal_dt(self) -> float:
        """Internal step dt = T / n_sub [s]."""
        return self.period / self.substeps
