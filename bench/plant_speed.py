"""Plant simulation speed per shipped robot: in-process and as the plant_sim node over DDS.

    .venv/bin/python bench/plant_speed.py [--seconds S] [--repeats N] [--no-dds]

For each robot (defaults: 2 kHz internal steps, 500 Hz sensors):
- plant only: `plant.step(0.5 ms)` four times per sensor period plus one read of the true
  outputs (joints, torque, strain, tip acceleration) — the plant authors' figure;
- SimLoop: the plant_sim core as the node runs it (held square-wave torque, watchdog,
  noisy/quantised sensors via SensorBank every period) — the in-process figure;
  the ratio SimLoop/plant-only is the loop's overhead;
- node: plant_sim in its own process, `clock_mode: freerun`, one subscriber in this
  process; the node's own real-time factor (status, 2 s window) and the samples delivered.
Figures: internal steps per wall second and real-time factor (sim s per wall s), median of
`--repeats` runs after a warm-up; also per CPU second (process time, all threads) and the
fastest repeat (the least disturbed one on a shared machine). Last line:
`tudora3_rtf=<x> piezo_link_rtf=<y> fem_link_rtf=<z>` with the in-process SimLoop real-time
factors (wall clock, medians).
"""
from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from flexarm_nodes.models.registry import build_plant
from flexarm_nodes.paths import shipped_robots
from flexarm_nodes.sim.config import SimConfig
from flexarm_nodes.sim.loop import SimLoop

ORDER = ('tudora3', 'piezo_link', 'fem_link')


def _amplitude(loop: SimLoop) -> np.ndarray:
    return np.where(np.isfinite(loop.limits), 0.05 * loop.limits, 0.1)


def plant_only(robot: str, seconds: float, repeats: int) -> tuple[float, float, float]:
    """(steps/s, RTF wall, RTF cpu) of bare plant.step with a sensor-rate output read."""
    plant = build_plant(robot)
    cfg = SimConfig()
    dt, sub, n = cfg.internal_dt, cfg.substeps, int(round(seconds / cfg.period))
    amp = _amplitude(SimLoop(plant, cfg))
    volts = np.zeros(len(plant.pzt_names)) if plant.pzt_names else None
    plant.step(dt, amp, volts)  # warm-up: discretisations, caches
    walls, cpus = [], []
    for _ in range(repeats):
        plant.reset()
        w0, c0 = time.perf_counter(), time.process_time()
        for k in range(n):
            tau = amp if (k // 50) % 2 else -amp
            for _ in range(sub):
                plant.step(dt, tau, volts)
            plant.joint_positions()
            plant.joint_velocities()
            plant.applied_torque()
            plant.strain()
            plant.tip_acceleration()
        walls.append(time.perf_counter() - w0)
        cpus.append(max(time.process_time() - c0, 1e-9))
    w, c = statistics.median(walls), statistics.median(cpus)
    return n * sub / w, seconds / w, seconds / c


def sim_loop(robot: str, seconds: float, repeats: int) -> tuple[float, float, float, float]:
    """(steps/s, RTF wall, RTF cpu, RTF of the fastest repeat) of SimLoop.advance with
    sensors sampled every period."""
    loop = SimLoop(build_plant(robot), SimConfig(command_timeout=0.0))
    amp = _amplitude(loop)
    n = int(round(seconds / loop.period))
    loop.offer_torque([], amp, 0.0)
    loop.advance()  # warm-up
    walls, cpus = [], []
    for _ in range(repeats):
        loop.reset()
        w0, c0 = time.perf_counter(), time.process_time()
        for k in range(n):
            if k % 50 == 0:
                loop.offer_torque([], amp if (k // 50) % 2 else -amp, loop.t)
            loop.advance()
        walls.append(time.perf_counter() - w0)
        cpus.append(max(time.process_time() - c0, 1e-9))
    w, c = statistics.median(walls), statistics.median(cpus)
    return n * loop.substeps / w, seconds / w, seconds / c, seconds / min(walls)


def node_over_dds(robot: str, sim_seconds: float):
    from flexarm_nodes.cli.dds_probe import run_plant_over_dds

    return run_plant_over_dds({'robot': robot, 'clock_mode': 'freerun',
                               'stop_after': float(sim_seconds), 'wait_for_subscribers': 1,
                               'status_period': 0.1, 'command_timeout': 0.0,
                               'marker_rate': 30.0}, timeout=120.0)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--seconds', type=float, default=2.0, help='sim seconds per repeat')
    ap.add_argument('--repeats', type=int, default=5)
    ap.add_argument('--no-dds', action='store_true', help='skip the node runs')
    a = ap.parse_args(argv)
    robots = [r for r in ORDER if r in shipped_robots()]
    rtf = {}
    print(f'{"robot":12s} {"plant steps/s":>14s} {"plant RTF":>10s} {"(cpu)":>8s} '
          f'{"loop steps/s":>13s} {"loop RTF":>9s} {"(cpu)":>8s} {"(best)":>8s} '
          f'{"loop/plant":>10s}')
    for robot in robots:
        secs = a.seconds / 2 if robot == 'tudora3' else a.seconds
        ps, pw, pc = plant_only(robot, secs, a.repeats)
        ls, lw, lc, lb = sim_loop(robot, secs, a.repeats)
        rtf[robot] = lw
        print(f'{robot:12s} {ps:14,.0f} {pw:9.1f}x {pc:7.1f}x {ls:13,.0f} {lw:8.1f}x '
              f'{lc:7.1f}x {lb:7.1f}x {lw / pw:10.2f}')
    if not a.no_dds:
        print('\nplant_sim node, freerun over DDS (own process, one subscriber):')
        for robot in robots:
            r = node_over_dds(robot, 4.0)
            print(f'  {robot:12s} node RTF {r.node_rtf:6.1f}x  ({r.samples} of 2001 '
                  f'joint_states delivered, exit {r.exit_code})')
    print(' '.join(f'{r}_rtf={rtf.get(r, float("nan")):.1f}' for r in ORDER))
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
