"""`flexarm tune ROBOT`: GA tuning of the strain-feedback gains by batch simulation.

[EAMPC] §2: the gains k_{j,i} of ξ_j = Σ k_{j,i} δ_i are tuned by a genetic algorithm during
movements around the configuration of highest controllability. Runs in one process (the
in-process closed loop, no ROS), prints the configuration, the gains and the resulting decay
rate of each tuned plane next to the untuned one, and can write a vibration_damping
parameter file (--out).
"""
from __future__ import annotations

import argparse
import sys

import numpy as np
import yaml


def register(sub) -> None:
    p = sub.add_parser('tune', help='GA tuning of strain-feedback gains (batch simulation)',
                       description='Tune the strain_feedback gains k_ji ([EAMPC] eq. 1) by a '
                       'genetic algorithm over in-process closed-loop runs around the '
                       'configuration of highest geometric controllability; prints the gains '
                       'and the resulting decay rates.')
    p.add_argument('robot', nargs='?', default='tudora3',
                   help='shipped robot name or robot YAML (default tudora3)')
    p.add_argument('--q', type=float, nargs='+', metavar='RAD',
                   help='tuning configuration (default: highest controllability)')
    p.add_argument('--k-max', type=float, default=0.003, metavar='RAD_S_PER_UE',
                   help='search range |k| <= K_MAX rad/s per µε (default 0.003, the order '
                   'of [EAMPC] Table 1)')
    p.add_argument('--population', type=int, default=10, help='GA population (default 10)')
    p.add_argument('--generations', type=int, default=6, help='GA generations (default 6)')
    p.add_argument('--seed', type=int, default=0, help='GA random seed (default 0)')
    p.add_argument('--duration', type=float, default=4.0, metavar='S',
                   help='simulated time per evaluation (default 4 s)')
    p.add_argument('--bandwidth', type=float, default=8.0, metavar='HZ',
                   help='PI velocity-loop bandwidth (default 8 Hz)')
    p.add_argument('--move-velocity', type=float, default=0.3, metavar='RAD_S',
                   help='peak joint velocity of the tuning move (default 0.3 rad/s)')
    p.add_argument('--accel-max', type=float, default=1.0, metavar='RAD_S2',
                   help='joint acceleration limit of the move (default 1 rad/s², [EAMPC])')
    p.add_argument('--out', metavar='FILE', default='',
                   help='write a vibration_damping parameter YAML with the gains')
    p.set_defaults(func=run)


def _check(args) -> str | None:
    if not args.k_max > 0:
        return f'--k-max {args.k_max}: must be > 0'
    if args.population < 4 or args.generations < 1:
        return '--population must be >= 4 and --generations >= 1'
    for name in ('duration', 'bandwidth', 'move_velocity', 'accel_max'):
        v = getattr(args, name)
        if not (np.isfinite(v) and v > 0):
            return f'--{name.replace("_", "-")} {v}: must be > 0'
    return None


def run(args: argparse.Namespace) -> int:
    from flexarm_nodes.control.cascade import LimitSettings, PiSettings
    from flexarm_nodes.control.closed_loop import RunSpec
    from flexarm_nodes.control.tuning import GaSettings, tune_strain_gains
    from flexarm_nodes.models.registry import build_plant

    why = _check(args)
    if why:
        print(f'flexarm tune: {why}', file=sys.stderr)
        return 2
    plant = build_plant(args.robot)          # ConfigError → exit 2 in main
    if not plant.gauge_names:
        print(f'flexarm tune: {plant.name} has no strain gauge to feed back', file=sys.stderr)
        return 2
    q = None
    if args.q is not None:
        if len(args.q) != plant.n_joints:
            print(f'flexarm tune: --q needs {plant.n_joints} values '
                  f'({", ".join(plant.joint_names)}), got {len(args.q)}', file=sys.stderr)
            return 2
        q = np.array(args.q)
    base = RunSpec(duration=args.duration, pi=PiSettings(bandwidth_hz=args.bandwidth),
                   limits=LimitSettings(velocity_max=(2.0,), acceleration_max=(args.accel_max,)))
    ga = GaSettings(population=args.population, generations=args.generations, seed=args.seed)

    def progress(gen: int, best: float) -> None:
        print(f'  generation {gen}/{ga.generations}: best relative residual energy '
              f'{best:.4g}', flush=True)

    print(f'{plant.name}: tuning strain_feedback gains (GA {ga.population} x '
          f'{ga.generations}, |k| <= {args.k_max:g} rad/s/µε)')
    res = tune_strain_gains(plant, base, k_max=args.k_max, ga=ga,
                            move_velocity=args.move_velocity, q=q, progress=progress)
    qs = ', '.join(f'{v:.4g}' for v in res.q)
    print(f'configuration q = [{qs}] rad ({res.evaluations} simulations)')
    for (j, i), d, d0 in zip(res.pairs, res.decay, res.baseline_decay):
        print(f'k_{j + 1},{i + 1} ({plant.joint_names[j]} <- {plant.gauge_names[i]}) = '
              f'{res.gains[j, i]:.5g} rad/s/µε   decay rate {d:.3g} 1/s (gains 0: {d0:.3g} 1/s)')
    print(f'relative residual energy {res.fitness:.4g} (gains 0: {res.baseline_fitness:.4g}, '
          'one per plane)')
    print('strain_gains: [' + ', '.join(f'{v:.6g}' for v in res.gains.reshape(-1)) + ']')
    if args.out:
        doc = {'/**': {'ros__parameters': {
            'law': 'strain_feedback',
            'strain_gains': [float(v) for v in res.gains.reshape(-1)]}}}
        with open(args.out, 'w') as fh:
            yaml.safe_dump(doc, fh, sort_keys=False)
        print(f'wrote {args.out}')
    return 0
