"""SimLoop: the plant integrated one sensor period at a time, with held, validated inputs.

Per sensor period [t_k, t_{k+1}) (config: T, n_sub internal steps of dt = T / n_sub):

1. inputs: the held motor torque and PZT voltage (zero-order hold). If the watchdog finds the
   torque command stale (age > command_timeout at the caller's `now`), the safe behaviour
   replaces it: 'brake' → :class:`~flexarm_nodes.sim.safety.BrakeLaw` torque from the
   measured joint velocities (plus the plant's static holding torque ``gravity_torque(q)``
   if it has the GRAVITY_TORQUE capability), 'zero_torque' → 0; a stale PZT voltage becomes 0 V.
2. integration: ``plant.step_n(dt, m, ...)`` per segment of constant inputs; segments break
   where a disturbance pulse starts or ends (quantised to internal steps).
3. sample k+1: joint position/velocity/applied torque (exact), strain and tip acceleration
   through seeded SensorBanks built from the plant's ``gauge_channels`` / ``accel_channels``
   (:mod:`flexarm_nodes.models.robot_facts`; perfect channels if the plant has none).

Time is integer nanoseconds on the sample grid (t_k = k·T), so stamps are exact.
"""
from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from flexarm_msgs_py.values import Wrench
from flexarm_nodes.control.configuration_model import ConfigurationModel
from flexarm_nodes.models.plant import Capability, Plant
from flexarm_nodes.models.robot_facts import (  # noqa: F401 (re-exported until callers move)
    ACCEL_AXES,
    accel_channels,
    gauge_channels,
    joint_inertia,
    torque_limits,
)
from flexarm_nodes.models.sensors import SensorBank
from flexarm_nodes.sim.commands import HeldCommand
from flexarm_nodes.sim.config import NS_PER_S, SimConfig
from flexarm_nodes.sim.disturbances import PulseQueue
from flexarm_nodes.sim.errors import SimError
from flexarm_nodes.sim.safety import BrakeLaw
from flexarm_nodes.sim.wrench_frames import to_world

GRAVITY_REFRESH = 0.002   # [rad] the brake's holding torque is re-evaluated past this


class SensorSample:
    """Everything plant_sim publishes for one sample (stamp t_k): joint position [rad],
    velocity [rad/s], effort = applied torque [N·m], measured strain [µε], measured tip
    acceleration [m/s²], and whether the torque command was stale."""

    __slots__ = ('stamp_ns', 'position', 'velocity', 'effort', 'strain', 'accel', 'stale')

    def __init__(self, stamp_ns: int, position: np.ndarray, velocity: np.ndarray,
                 effort: np.ndarray, strain: np.ndarray, accel: np.ndarray,
                 stale: bool) -> None:
        self.stamp_ns = stamp_ns
        self.position = position
        self.velocity = velocity
        self.effort = effort
        self.strain = strain
        self.accel = accel
        self.stale = stale

    @property
    def t(self) -> float:
        return self.stamp_ns / NS_PER_S


class SimLoop:
    """A plant with held inputs, a watchdog, disturbance pulses and sensors."""

    def __init__(self, plant: Plant, config: SimConfig | None = None) -> None:
        self.plant = plant
        self.config = config or SimConfig()
        c = self.config
        self.period_ns = c.period_ns
        self.period = c.period
        self.substeps = c.substeps
        self.dt = c.internal_dt
        g_seed, a_seed = np.random.SeedSequence(c.seed).spawn(2)
        self.gauges = SensorBank(gauge_channels(plant), np.random.default_rng(g_seed))
        self.accel_bank = SensorBank(accel_channels(plant), np.random.default_rng(a_seed))
        self.torque_cmd = HeldCommand(plant.joint_names, 'motor_effort.effort')
        self.pzt_cmd = HeldCommand(plant.pzt_names, 'pzt_voltage.effort')
        self.pulses = PulseQueue()
        self.limits = torque_limits(plant)
        self.brake = BrakeLaw(joint_inertia(plant), self.limits, c.brake_bandwidth)
        self.k = 0
        self.internal_steps = 0
        self.stale = False
        self.stale_events = 0
        self._zero_tau = np.zeros(plant.n_joints)
        self._zero_acc = np.zeros(3)
        self._timeout = float(c.command_timeout)
        self._brake_on_stale = c.stale_behavior == 'brake'
        self.has_accel = bool(plant.accel_frame)
        # the brake's holding torque, re-evaluated only when q moved 2 mrad (a static Newton
        # solve per evaluation: ≈ 0.4 ms on tudora3, too much for every cycle of an overload)
        self._gravity = (ConfigurationModel(plant.gravity_torque, plant.n_joints,
                                            GRAVITY_REFRESH, 'gravity torque')
                         if Capability.GRAVITY_TORQUE in plant.capabilities else None)
        self._zero_v = np.zeros(len(plant.pzt_names)) if plant.pzt_names else None
        self._chain = plant.kinematics()  # link frames of link-frame wrenches
        #: set by the caller when the torque stream is known to be gone (the realtime command
        #: gate found it silent): the safe behaviour applies at once, not after the timeout
        self.commands_absent = False

    # ------------------------------------------------------------ time
    @property
    def t_ns(self) -> int:
        """Sim time of the current sample t_k [ns]."""
        return self.k * self.period_ns

    @property
    def t(self) -> float:
        """Sim time of the current sample t_k [s]."""
        return self.t_ns / NS_PER_S

    # ------------------------------------------------------------ set-up
    def reset(self, q0: Sequence[float] | None = None,
              elastic: Sequence[float] | None = None,
              elastic_velocity: Sequence[float] | None = None) -> None:
        """Start configuration at t = 0 (elastic coordinates at static equilibrium unless
        `elastic` is given); commands, pulses and the brake are cleared."""
        self.plant.reset(q0, None, static=True)
        if elastic is not None and len(elastic):
            self.plant.set_elastic_state(elastic, elastic_velocity)
        self.k = 0
        self.internal_steps = 0
        self.torque_cmd.clear()
        self.pzt_cmd.clear()
        self.pulses = PulseQueue()
        self.brake = BrakeLaw(joint_inertia(self.plant), self.limits,
                              self.config.brake_bandwidth)
        self.stale = False

    # ------------------------------------------------------------ inputs
    def offer_torque(self, names: Sequence[str], values: Sequence[float], now: float,
                     stamp_ns: int | None = None) -> bool:
        """A motor_effort command received at `now`; False if dropped (never applied)."""
        return self.torque_cmd.offer(names, values, now, stamp_ns)

    def offer_pzt(self, names: Sequence[str], values: Sequence[float], now: float,
                  stamp_ns: int | None = None) -> bool:
        """A pzt_voltage command received at `now`; False if dropped (never applied)."""
        return self.pzt_cmd.offer(names, values, now, stamp_ns)

    def disturb(self, wrench: Wrench, start: float | None = None) -> None:
        """Apply `wrench` for config.disturbance_duration from `start` (default: now, t_k)."""
        self.pulses.add(wrench, self.t if start is None else start,
                        self.config.disturbance_duration)

    @property
    def dropped(self) -> int:
        """Commands rejected so far (wrong length, unknown names, NaN/Inf)."""
        return self.torque_cmd.dropped + self.pzt_cmd.dropped

    def _inputs(self, now: float) -> tuple[np.ndarray, np.ndarray | None]:
        timeout = self._timeout
        tc = self.torque_cmd
        stale = self.commands_absent or (
            timeout > 0 and (tc.received_at is None or now - tc.received_at > timeout))
        if stale != self.stale:
            self.stale = stale
            self.brake.reset()
            if stale:
                self.stale_events += 1
        if not stale:
            tau = tc.values
        elif self._brake_on_stale:
            hold = self._gravity(self.plant.joint_positions()) if self._gravity else 0.0
            tau = self.brake.torque(self.plant.joint_velocities(), self.period, hold)
        else:
            tau = self._zero_tau
        volts = self._zero_v
        pc = self.pzt_cmd
        if volts is not None and pc.received_at is not None and not (
                timeout > 0 and now - pc.received_at > timeout):
            volts = pc.values
        return tau, volts

    # ------------------------------------------------------------ stepping
    def advance(self, now: float | None = None, sample: bool = True) -> SensorSample | None:
        """Integrate t_k → t_{k+1}; `now` is the watchdog's clock (default: sim time t_k).
        Returns sample k+1 (None with sample=False, for batch runs)."""
        t0 = self.k * self.period_ns / NS_PER_S
        tau, volts = self._inputs(t0 if now is None else now)
        if not self.pulses.pulses:
            self.plant.step_n(self.dt, self.substeps, tau, volts, ())
        else:
            self._advance_with_pulses(t0, tau, volts)
        self.k += 1
        self.internal_steps += self.substeps
        if not sample:
            return None
        return self.sample()

    def run(self, n: int, now: float | None = None) -> None:
        """n periods without sampling (batch runs); the watchdog clock stays at `now`."""
        for _ in range(int(n)):
            self.advance(now, sample=False)

    def _advance_with_pulses(self, t0: float, tau: np.ndarray,
                             volts: np.ndarray | None) -> None:
        dt, n = self.dt, self.substeps
        cuts = sorted({min(n - 1, max(1, round((e - t0) / dt)))
                       for e in self.pulses.edges(t0, t0 + self.period)})
        done = 0
        for m in [*cuts, n]:
            if m > done:
                wrenches = self.pulses.active(t0 + (done + 0.5) * dt)
                if wrenches:  # link-frame components → world (sim/wrench_frames.py)
                    wrenches = to_world(wrenches, self._chain, self.plant.link_names,
                                        self.plant.joint_positions())
                self.plant.step_n(dt, m - done, tau, volts, wrenches)
                done = m
        self.pulses.prune(t0 + self.period)

    def sample(self) -> SensorSample:
        """Sensor values at the current sample t_k (the plant's output arrays, which are new
        arrays per call by the Plant contract, are used as they are). Raises SimError naming
        the quantity when any of them is not finite: nothing non-finite is ever published."""
        p = self.plant
        q = np.asarray(p.joint_positions(), dtype=float)
        v = np.asarray(p.joint_velocities(), dtype=float)
        effort = np.asarray(p.applied_torque(), dtype=float)
        strain = self.gauges.measure(p.strain())
        accel = self.accel_bank.measure(p.tip_acceleration()) if self.has_accel \
            else self._zero_acc
        # one sum per sample (≈ 1 µs): a NaN or Inf anywhere makes it non-finite
        total = q.sum() + v.sum() + effort.sum() + strain.sum() + accel.sum()
        if not math.isfinite(total):
            for what, a in (('joint positions', q), ('joint velocities', v),
                            ('applied torques', effort), ('strains', strain),
                            ('accelerations', accel)):
                if not np.all(np.isfinite(a)):
                    raise SimError(f'{p.name}: {what} became non-finite at t = '
                                   f'{self.t:.6g} s')
        return SensorSample(self.k * self.period_ns, q, v, effort, strain, accel, self.stale)
