"""tudora3's SimLoop real-time factor, this checkout's plant against an older revision's.

    .venv/bin/python bench/fs_speed_ab.py [--rev f7778a3] [--pairs 6] [--seconds 1]

Loads `flexarm_nodes/models/finite_segment_plant.py` of git revision --rev into a temporary
module, builds both plants from the same robot file (with and without the stops and
torque–speed line, which the old plant ignores) and runs them as plant_sim's SimLoop does,
interleaved pair by pair so the machine's load hits both alike. Workloads: `hold` (a PD law
holding q = (0, −0.5, 0.8) with gravity feed-forward, a new command every sample) and
`square` (bench/plant_speed.py's ±5 % square-wave torque: the arm falls). Prints the median
CPU-time real-time factors and the median ratio new/old per workload; last line
`limits_hold_ratio=<r> limits_square_ratio=<r> nolimits_hold_ratio=<r> nolimits_square_ratio=<r>`.
"""
from __future__ import annotations

import argparse
import importlib.util
import statistics
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml

from flexarm_nodes.models.finite_segment_plant import FiniteSegmentPlant
from flexarm_nodes.models.finite_segment_spec import parse_arm
from flexarm_nodes.models.spec import Fields
from flexarm_nodes.paths import robot_file
from flexarm_nodes.sim.config import SimConfig
from flexarm_nodes.sim.loop import SimLoop

Q_HOLD = np.array([0.0, -0.5, 0.8])


def old_plant_class(rev: str):
    src = subprocess.run(['git', 'show', f'{rev}:flexarm_nodes/models/finite_segment_plant.py'],
                         check=True, capture_output=True, text=True,
                         cwd=Path(__file__).resolve().parent).stdout
    path = Path(tempfile.mkdtemp()) / 'old_finite_segment_plant.py'
    path.write_text(src)
    spec = importlib.util.spec_from_file_location('old_finite_segment_plant', path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod.FiniteSegmentPlant


def arm(limits: bool):
    d = yaml.safe_load(robot_file('tudora3').read_text())
    if not limits:
        for j in d['joints']:
            j.pop('stops', None)
            j['actuator'].pop('no_load_speed', None)
    return parse_arm(Fields(d, '', 'tudora3.yaml'))


def cpu_rtf(plant, workload: str, seconds: float) -> float:
    loop = SimLoop(plant, SimConfig(command_timeout=0.0))
    amp = 0.05 * np.array([60.0, 60.0, 20.0])
    loop.offer_torque([], amp, 0.0)
    loop.advance()
    hold = workload == 'hold'
    loop.reset(Q_HOLD if hold else None)
    g = plant.gravity_torque(Q_HOLD)
    c0 = time.process_time()
    for k in range(int(round(seconds / loop.period))):
        if hold:
            q, v = plant.joint_positions(), plant.joint_velocities()
            loop.offer_torque([], g + 100.0 * (Q_HOLD - q) - 20.0 * v, loop.t)
        elif k % 50 == 0:
            loop.offer_torque([], amp if (k // 50) % 2 else -amp, loop.t)
        loop.advance()
    return seconds / (time.process_time() - c0)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--rev', default='f7778a3', help='git revision of the old plant')
    ap.add_argument('--pairs', type=int, default=6)
    ap.add_argument('--seconds', type=float, default=1.0, help='sim seconds per run')
    a = ap.parse_args(argv)
    Old = old_plant_class(a.rev)
    summary = []
    for limits in (True, False):
        spec = arm(limits)
        for workload in ('hold', 'square'):
            old, new = [], []
            for _ in range(a.pairs):
                old.append(cpu_rtf(Old(spec), workload, a.seconds))
                new.append(cpu_rtf(FiniteSegmentPlant(spec), workload, a.seconds))
            ratio = statistics.median(n / o for n, o in zip(new, old))
            print(f'{"robot limits" if limits else "no limits":12s} {workload:6s} '
                  f'old {statistics.median(old):5.1f}x  new {statistics.median(new):5.1f}x  '
                  f'(CPU real-time factor)  new/old {ratio:.2f}', flush=True)
            summary.append(f'{"limits" if limits else "nolimits"}_{workload}_ratio={ratio:.2f}')
    print(' '.join(summary))
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
