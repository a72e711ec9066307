"""`flexarm robots [NAME]`: the shipped robots and their natural frequencies."""
from __future__ import annotations

import argparse
import math

from flexarm_nodes.paths import shipped_robots


def register(sub) -> None:
    p = sub.add_parser('robots', help='list the shipped robots and their natural frequencies',
                       description='Without NAME: one line per shipped robot (joints, '
                       'linearised clamped natural frequencies). With NAME (or a robot YAML '
                       'path): its channels and the first modes measured by flexarm (free '
                       'decay and linearised) next to the closed-form reference.')
    p.add_argument('name', nargs='?', metavar='NAME', help='robot name or robot YAML path')
    p.set_defaults(func=run)


def _hz(v: float) -> str:
    return f'{v:9.4f}' if math.isfinite(v) else f'{"-":>9s}'


def print_facts(facts) -> None:
    print(f'{facts.name}: joints {", ".join(facts.joints)}; gauges '
          f'{", ".join(facts.gauges) or "-"}; PZT {", ".join(facts.pzts) or "-"}; '
          f'accelerometer {facts.accel_frame or "-"}')
    print(f'  {"mode":>4s} {"free decay":>10s} {"linearised":>10s} {"reference":>10s}'
          f' {"decay/ref-1":>11s}  gauge')
    for m, ref in zip(facts.modes, facts.reference.hz):
        err = (m.measured_hz / ref - 1) * 100 if math.isfinite(ref) else math.nan
        e = f'{err:10.2f}%' if math.isfinite(err) else f'{"-":>11s}'
        print(f'  {m.index:4d} {_hz(m.measured_hz):>10s} {_hz(m.linearized_hz):>10s} '
              f'{_hz(ref):>10s} {e}  {m.gauge or "-"}')
    print(f'  [Hz; joints clamped, q = 0; reference: {facts.reference.note}]')
    if facts.poses:
        print_poses(facts.poses)


def print_poses(poses) -> None:
    """Per named pose: the coupled modes (motors locked, motors free) and the single-joint
    closed forms per joint (models/pose_modes.py)."""
    print('  natural frequencies per pose [Hz] (links at rest under gravity; coupled modes '
          'ascending, single-joint closed forms in joint order; * = test pose):')
    rows = (('locked', 'coupled, motors locked'),
            ('single_locked', 'closed form √(K_j/M_jj), joint j'),
            ('free', 'coupled, motors free'),
            ('single_free', 'closed form √(K_j(1/B_j+1/M_jj)), joint j'))
    for p in poses:
        q = ', '.join(f'{v:.4g}' for v in p.q)
        print(f'  {p.name}{"*" if p.test else ""}: q = [{q}] rad')
        for field, label in rows:
            hz = ' '.join(f'{v:8.3f}' for v in getattr(p, field))
            print(f'    {label:42s} {hz}')


def run(args: argparse.Namespace) -> int:
    from flexarm_nodes.sim.robot_facts import robot_facts

    if args.name:
        print_facts(robot_facts(args.name, measure=True))
        return 0
    for name in shipped_robots():
        f = robot_facts(name, measure=False)
        hz = ', '.join(f'{m.linearized_hz:.3f}' for m in f.modes)
        print(f'{name:12s} joints {len(f.joints)}  gauges {len(f.gauges)}  PZT '
              f'{len(f.pzts)}  first modes (joints clamped, q = 0) [Hz]: {hz}')
    return 0
