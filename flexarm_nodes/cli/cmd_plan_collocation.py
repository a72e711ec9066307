"""`flexarm plan line` and `flexarm plan collocation` (the options are registered by
cmd_plan.py; the work is offline/plan_collocation.py; docs/collocation.md). Exit codes: 0
written, 2 bad input or a failed solve (one line on stderr, nothing written)."""
from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np


def _settings(args: argparse.Namespace):
    from flexarm_nodes.errors import ConfigError
    from flexarm_nodes.planning.collocation import CollocationSettings

    tol, rot = args.path_tolerance, args.orientation_tolerance
    for flag, v, hi, unit in (('--path-tolerance', tol, 1000.0, 'mm'),
                              ('--orientation-tolerance', rot, 1000.0, 'mrad')):
        if not (math.isfinite(v) and (v == 0 or 1e-3 <= v <= hi)):
            raise ConfigError(f'{flag} {v:g} {unit}: expected 0 (off) or a value in '
                              f'[0.001, {hi:g}] {unit}')
    n = args.nodes
    if not 4 <= n <= 40:
        raise ConfigError(f'--nodes {n}: expected an integer in [4, 40]')
    return CollocationSettings(n_intervals=n, path_tolerance=tol * 1e-3 if tol else None,
                               orientation_tolerance=rot * 1e-3 if rot else None,
                               frame=args.frame)


def run_cartesian(args: argparse.Namespace) -> int:
    from flexarm_nodes.errors import ConfigError
    from flexarm_nodes.models.registry import build_plant
    from flexarm_nodes.offline.plan_collocation import plan_collocation_move, plan_line_move
    from flexarm_nodes.offline.trajectory_file import TrajectoryFileError, load, save
    from flexarm_nodes.planning.collocation import flange_path

    if Path(args.out).exists() and not args.force:
        raise ConfigError(f'--out {args.out}: already exists (--force overwrites it)')
    plant = build_plant(args.robot)
    res = None
    if args.method == 'line':
        if args.q_from is None or args.to_point is None:
            raise ConfigError('method line: needs --from Q… (start joint positions) and '
                              '--to-point X Y Z [mm]')
        q0 = [math.radians(v) for v in args.q_from] if args.deg else args.q_from
        planned = plan_line_move(plant, args.robot, q0, args.to_point, args.speed, args.ramp,
                                 args.dt, args.frame)
    else:
        if not args.original:
            raise ConfigError('method collocation: needs --original FILE (a trajectory file '
                              'to re-plan, e.g. from `flexarm plan line`)')
        settings = _settings(args)
        original = load(args.original, plant)
        print(f'collocation: N = {settings.n_intervals}, IPOPT ...', flush=True)
        planned, res = plan_collocation_move(plant, original, settings, args.model)
    try:
        path = save(args.out, planned, plant, overwrite=args.force)
    except TrajectoryFileError as err:
        raise TrajectoryFileError(f'the planned move is not executable: {err}') from None
    tr = planned.trajectory
    p = flange_path(plant.model, args.frame, np.asarray(tr.positions)[[0, -1]]) * 1e3
    print(f'{planned.method} move for {planned.robot}: {len(tr.times)} points, '
          f'{planned.duration:.3f} s, {args.frame} {np.round(p[0], 1).tolist()} -> '
          f'{np.round(p[1], 1).tolist()} mm')
    if res is not None:
        print(f'IPOPT {res.status} ({res.message}) after {res.iterations} iterations, '
              f'{res.solve_time:.2f} s; J = {res.objective:.3f} × the initial guess\'s; max '
              f'path deviation (eq. 21) {res.max_deviation * 1e3:.2f} mm')
    a = np.max(np.abs(tr.accelerations), axis=0)
    print('  peak |q̈| [rad/s²]: ' + ', '.join(f'{n} {v:.2f}' for n, v in
                                             zip(tr.joint_names, a)))
    print(f'written: {path}')
    return 0
