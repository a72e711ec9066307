"""`flexarm plan {quintic,ga,shaped} --robot R --from Q… --to Q… --duration T --out FILE`:
plan a rest-to-rest move offline and write it as a trajectory file for `flexarm execute`
(docs/offline.md, "flexarm plan and flexarm execute"). `flexarm plan line --robot R --from
Q… --to-point X Y Z` (a straight flange line through IK) and `flexarm plan collocation
--robot R --original FILE` (its Chebyshev-collocation re-plan) are in docs/collocation.md.

The request is checked before any work (joint counts, positions inside the limits, a duration
long enough for the velocity and acceleration limits: the shortest that works is named), the
result is validated as the file will be on loading, then written. Exit codes: 0 written,
2 bad input or an impossible request (one line on stderr, nothing written).
"""
from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np
import yaml

from flexarm_nodes.offline.trajectory_file import METHODS, TrajectoryFileError

SHAPER_KINDS = ('zv', 'zvd', 'ei', '2hump_ei')


def register(sub) -> None:
    p = sub.add_parser('plan', help='plan a move offline and write a trajectory file',
                       description='Plan a rest-to-rest move from --from to --to in '
                       '--duration seconds and write it as a trajectory file (YAML, '
                       'docs/offline.md) for `flexarm execute`. quintic: the fifth-order '
                       'polynomial; ga: [OptPZT]\'s GA-optimised knot deviations '
                       '(piezo_link); shaped: the quintic convolved with an input shaper for '
                       'the modes at the start and goal poses (linearisation, or --modes); '
                       'line: a straight flange line from --from to --to-point at --speed '
                       'through IK; collocation: [Liang2024]\'s Chebyshev-collocation '
                       're-plan of --original, same duration (docs/collocation.md).')
    p.add_argument('method', choices=METHODS, help='how to plan the move')
    p.add_argument('--robot', required=True, help='robot name or robot YAML file')
    p.add_argument('--from', dest='q_from', nargs='+', type=float, default=None,
                   metavar='Q', help='start joint positions [rad] (or deg with --deg)')
    p.add_argument('--to', dest='q_to', nargs='+', type=float, default=None, metavar='Q',
                   help='goal joint positions [rad] (or deg with --deg)')
    p.add_argument('--duration', type=float, default=None, metavar='T',
                   help='move time [s] (shaped: of the quintic, the shaper adds its time)')
    p.add_argument('--to-point', nargs=3, type=float, default=None, metavar=('X', 'Y', 'Z'),
                   help='line: end point of the flange line, world frame [mm]')
    p.add_argument('--speed', type=float, default=200.0, metavar='MM/S',
                   help='line: cruise speed [mm/s] (default 200, [Liang2024])')
    p.add_argument('--ramp', type=float, default=0.5, metavar='S',
                   help='line: cosine speed-ramp time [s] (default 0.5)')
    p.add_argument('--frame', default='flange_tip',
                   help='line/collocation: the frame that follows the line (default '
                   'flange_tip)')
    p.add_argument('--original', metavar='FILE', default='',
                   help='collocation: the trajectory file to re-plan (e.g. from `plan line`)')
    p.add_argument('--nodes', type=int, default=12, metavar='N',
                   help='collocation: CGL intervals N, N + 1 nodes (default 12, 4 .. 40)')
    p.add_argument('--path-tolerance', type=float, default=2.0, metavar='MM',
                   help='collocation: flange box around the original path [mm] (default 2; '
                   '0 = no path constraint)')
    p.add_argument('--orientation-tolerance', type=float, default=10.0, metavar='MRAD',
                   help='collocation: flange rotation box [mrad] (default 10; 0 = free)')
    p.add_argument('--model', metavar='FILE', default='',
                   help='collocation: dynamics from this identified model file (`flexarm '
                   "identify-dynamics --out`) or this robot file's rigid link model (same "
                   "joints; default: the robot's own)")
    p.add_argument('--deg', action='store_true', help='--from/--to in degrees')
    p.add_argument('--shaper', default='zvd', choices=SHAPER_KINDS,
                   help='input shaper of method shaped (default zvd)')
    p.add_argument('--vtol', type=float, default=0.05, metavar='FRACTION',
                   help='EI shapers: tolerated vibration (0.01 .. 0.1; default 0.05)')
    p.add_argument('--modes', metavar='MODES.yaml', default='',
                   help='shaped: modes from this `flexarm identify` YAML instead of the '
                   'linearisation')
    p.add_argument('--dt', type=float, default=0.01, metavar='S',
                   help='time between the written points [s] (default 0.01)')
    p.add_argument('--generations', type=int, default=60, metavar='N',
                   help='ga: generations (default 60)')
    p.add_argument('--population', type=int, default=50, metavar='N',
                   help='ga: individuals per generation (default 50)')
    p.add_argument('--seed', type=int, default=0, help='ga: random seed (default 0)')
    p.add_argument('--pzt', action='store_true',
                   help='ga: optimise for the loop with the L-type PZT feedback (execute with '
                   'vibration_damping law:=pzt_velocity pzt_gains:=[-0.02])')
    p.add_argument('--bandwidth', type=float, default=0.0, metavar='HZ',
                   help="ga: the velocity_controller's PI bandwidth_hz (default: its default)")
    p.add_argument('--out', required=True, metavar='FILE', help='trajectory file to write')
    p.add_argument('--force', action='store_true', help='overwrite FILE if it exists')
    p.set_defaults(func=run)


def _modes_doc(path: str):
    from flexarm_nodes.offline.errors import ShaperError

    try:
        return yaml.safe_load(Path(path).read_text())
    except OSError as err:
        raise ShaperError(f'--modes {path}: {err.strerror or err}') from err
    except yaml.YAMLError as err:
        raise ShaperError(f'--modes {path}: not valid YAML') from err


def build_request(args: argparse.Namespace):
    """The PlanRequest of the command line (ConfigError, one line, for bad options)."""
    from flexarm_nodes.errors import ConfigError
    from flexarm_nodes.offline.optimisers import GaSettings
    from flexarm_nodes.offline.plan_request import PlanRequest

    conv = math.radians if args.deg else float
    if args.modes and args.method != 'shaped':
        raise ConfigError(f'--modes: only for method shaped, not {args.method}')
    if not (math.isfinite(args.vtol) and 0.01 <= args.vtol <= 0.1):
        raise ConfigError(f'--vtol {args.vtol:g}: expected a value in [0.01, 0.1]')
    if Path(args.out).exists() and not args.force:
        raise ConfigError(f'--out {args.out}: already exists (--force overwrites it)')
    ga = GaSettings(population=args.population, generations=args.generations,
                    seed=args.seed) if args.method == 'ga' else GaSettings()
    if (args.pzt or args.bandwidth) and args.method != 'ga':
        raise ConfigError(f'--pzt/--bandwidth: only for method ga, not {args.method}')
    if args.bandwidth and not (math.isfinite(args.bandwidth) and 0.1 <= args.bandwidth <= 200):
        raise ConfigError(f'--bandwidth {args.bandwidth:g} Hz: expected a value in [0.1, 200] '
                          'Hz')
    return PlanRequest(args.method, args.robot, tuple(conv(v) for v in args.q_from),
                       tuple(conv(v) for v in args.q_to), float(args.duration),
                       dt=float(args.dt), shaper=args.shaper.upper(), vtol=float(args.vtol),
                       modes_doc=_modes_doc(args.modes) if args.modes else None, ga=ga,
                       ga_pzt=bool(args.pzt), ga_bandwidth_hz=args.bandwidth or None)


def _need(args: argparse.Namespace) -> None:
    """--from, --to and --duration are required by quintic, ga and shaped (ConfigError)."""
    from flexarm_nodes.errors import ConfigError

    for flag, value in (('--from', args.q_from), ('--to', args.q_to),
                        ('--duration', args.duration)):
        if value is None:
            raise ConfigError(f'{flag}: required for method {args.method}')


def run(args: argparse.Namespace) -> int:
    if args.method in ('line', 'collocation'):
        from flexarm_nodes.cli.cmd_plan_collocation import run_cartesian

        return run_cartesian(args)
    _need(args)
    return _run_request(args)


def _run_request(args: argparse.Namespace) -> int:
    from flexarm_nodes.cli.progress_bar import ProgressBar
    from flexarm_nodes.models.registry import build_plant
    from flexarm_nodes.offline.plan_request import check_request, plan
    from flexarm_nodes.offline.trajectory_file import controller_limits, save

    req = build_request(args)
    plant = build_plant(req.robot)
    check_request(req, plant)
    bar = ProgressBar(req.ga.generations + 1, 'GA') if req.method == 'ga' else None

    def progress(g: int, best: float, mean: float) -> None:
        bar.update(g + 1, f'best={best:.3e} mean={mean:.3e}')

    result = plan(req, plant, on_generation=progress if bar is not None else None)
    if bar is not None:
        bar.close()
    try:
        path = save(args.out, result, plant, overwrite=args.force)
    except TrajectoryFileError as err:
        raise TrajectoryFileError(f'the planned move is not executable: {err}') from None
    tr, L = result.trajectory, controller_limits(plant)
    v = np.max(np.abs(tr.velocities), axis=0)
    a = np.max(np.abs(tr.accelerations), axis=0)
    print(f'{result.method} move for {result.robot}: {len(tr.times)} points, '
          f'{result.duration:.3f} s')
    if req.method == 'ga':
        from flexarm_nodes.control.cascade import PiSettings

        bw = req.ga_bandwidth_hz or PiSettings().bandwidth_hz
        print(f'optimised for: velocity_controller PI {bw:g} Hz, PZT feedback '
              + ('on (vibration_damping law pzt_velocity, gain -0.02 V·s/µε)' if req.ga_pzt
                 else 'off'))
    if result.shaper is not None:
        s = result.shaper
        modes = ', '.join(f'{f:.3f} Hz ζ={z:.4f}' for f, z in s.modes)
        print(f'shaper {s.kind}: {s.impulses} impulses, +{s.added_time * 1e3:.1f} ms, '
              f'modes {modes}')
    for j, name in enumerate(tr.joint_names):
        print(f'  {name}: {tr.positions[0, j]:.4f} -> {tr.positions[-1, j]:.4f} rad, peak '
              f'|v| {v[j]:.3f} rad/s (limit {L.velocity_max[j]:g}), peak |a| {a[j]:.2f} '
              f'rad/s² (limit {L.acceleration_max[j]:g})')
    print(f'written: {path}')
    return 0
