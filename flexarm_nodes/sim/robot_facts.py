"""What flexarm measures about a robot: natural frequencies three ways, in-process speed.

Used by `flexarm robots`, `flexarm demo` and bench/plant_speed.py.
- linearised: clamped modes of plant.linearize(q) (K_ee φ = ω² M_ee φ);
- free decay: time integration of each mode's free vibration (see :mod:`.free_decay`);
- reference: closed form / reference model (see :mod:`.reference`);
- speed: SimLoop (2 kHz internal, 500 Hz sensors, noisy sensors sampled every period,
  square-wave torque) sim seconds per wall second, median of repeats.
"""
from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from flexarm_nodes.models.plant import Capability, Plant
from flexarm_nodes.models.pose_modes import PoseModes
from flexarm_nodes.models.registry import build_plant
from flexarm_nodes.sim.config import SimConfig
from flexarm_nodes.sim.free_decay import ModeMeasurement, measure_clamped_modes
from flexarm_nodes.sim.loop import SimLoop
from flexarm_nodes.sim.reference import Reference, reference_frequencies


def modes_to_report(plant: Plant) -> int:
    """Elastic modes shown per robot: the plant's `n_report`, at most 3."""
    return int(min(plant.n_report, 3))


@dataclass(frozen=True)
class RobotFacts:
    name: str
    joints: tuple[str, ...]
    gauges: tuple[str, ...]
    pzts: tuple[str, ...]
    accel_frame: str
    modes: tuple[ModeMeasurement, ...]
    reference: Reference
    #: natural frequencies at the robot file's named poses (POSE_FREQUENCIES plants)
    poses: tuple[PoseModes, ...] = ()


def free_decay_step(plant: Plant, f_max: float) -> float:
    """Integration step for the free-decay runs: the joint hold (0.2/dt rad/s) at least 5×
    the highest measured mode, and no coarser than the plant's own step or 0.5 ms."""
    own = float(plant.internal_step)
    return float(min(own, 5e-4, 0.2 / (2 * np.pi * 5 * max(f_max, 1e-3))))


def robot_facts(robot: str, measure: bool = True) -> RobotFacts:
    """Build the robot and measure its first modes (measure=False: linearised only)."""
    plant = build_plant(robot)
    n = modes_to_report(plant)
    lin_hz = plant.linearize(np.zeros(plant.n_joints)).clamped_modes()[0][:n]
    if measure:
        dt = free_decay_step(plant, float(lin_hz[-1]))
        modes = measure_clamped_modes(plant, n_modes=n, dt=dt)
    else:
        modes = [ModeMeasurement(i + 1, float(f), float('nan'), '') for i, f in
                 enumerate(lin_hz)]
    poses = plant.pose_frequencies() if Capability.POSE_FREQUENCIES in plant.capabilities \
        else ()
    return RobotFacts(plant.name, plant.joint_names, plant.gauge_names, plant.pzt_names,
                      plant.accel_frame, tuple(modes), reference_frequencies(plant, n), poses)


def inprocess_speed(robot: str, seconds: float = 2.0, repeats: int = 3,
                    config: SimConfig | None = None) -> tuple[float, float]:
    """(internal plant steps per wall second, real-time factor) of SimLoop, median of
    `repeats` runs of `seconds` sim time after one warm-up period (cached
    discretisations)."""
    plant = build_plant(robot)
    loop = SimLoop(plant, config or SimConfig(command_timeout=0.0))
    lim = loop.limits
    amp = np.where(np.isfinite(lim), 0.05 * lim, 0.1)
    n = int(round(seconds / loop.period))
    loop.offer_torque([], amp, 0.0)
    loop.advance()
    rates, rtfs = [], []
    for _ in range(repeats):
        loop.reset()
        t0 = time.perf_counter()
        for k in range(n):
            if k % 50 == 0:
                loop.offer_torque([], amp if (k // 50) % 2 else -amp, loop.t)
            loop.advance()
        wall = time.perf_counter() - t0
        rates.append(n * loop.substeps / wall)
        rtfs.append(n * loop.period / wall)
    return float(np.median(rates)), float(np.median(rtfs))
