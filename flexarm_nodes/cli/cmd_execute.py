"""`flexarm execute FILE [--record DIR]`: send a trajectory file (`flexarm plan`) to a running
velocity_controller on ``trajectory_command``, show a progress bar over the move, wait until
the strain has settled and print the settling time and the residual peak
(docs/offline.md, "flexarm plan and flexarm execute"; the DDS side: cli/execute_client.py).

The file is loaded and validated before anything is sent (a malformed file: exit 2, one
line). Exit codes: 0 executed and settled; 1 no controller / plant / answer within the
timeouts, or not settled within --settle-timeout; 2 a bad file or option, the arm not at the
trajectory's start, or the controller rejected the trajectory (nothing moves); 130 Ctrl-C
(the controller holds: cli/execute_client.py).
"""
from __future__ import annotations

import argparse
import math
from pathlib import Path

from flexarm_nodes.errors import ConfigError

DEFAULT_THRESHOLD = 1.0     # µε: [OptPZT]'s 0.1 V settling band on piezo_link
NOISE_FACTOR = 5.0          # the band is at least this many gauge noise standard deviations


def register(sub) -> None:
    p = sub.add_parser('execute', help='execute a trajectory file on the running arm',
                       description='Send a trajectory file written by `flexarm plan` to the '
                       'velocity_controller (trajectory_command), follow the move with a '
                       'progress bar, wait until the strain has settled and print the '
                       'settling time and the residual peak. The arm must be at the '
                       "trajectory's start. Ctrl-C: the controller holds.")
    p.add_argument('file', metavar='FILE', help='trajectory file (`flexarm plan --out`)')
    p.add_argument('--record', metavar='DIR', default='',
                   help='record a bag of the execution to DIR (must not exist)')
    p.add_argument('--namespace', default='/flexarm', metavar='NS', help='arm namespace')
    p.add_argument('--discovery-timeout', type=float, default=10.0, metavar='S',
                   help='wait this long for the controller and the plant (default 10)')
    p.add_argument('--start-tolerance', type=float, default=0.05, metavar='RAD',
                   help="how far the arm may be from the trajectory's start (default 0.05)")
    p.add_argument('--threshold', type=float, default=0.0, metavar='UE',
                   help='settling band |strain − offset| [µε] (default: 1 µε, or 5 gauge '
                   'noise standard deviations if larger)')
    p.add_argument('--hold', type=float, default=1.0, metavar='S',
                   help='the strain must stay inside the band this long (default 1 s)')
    p.add_argument('--settle-timeout', type=float, default=30.0, metavar='S',
                   help='give up settling this long after the move (default 30 s)')
    p.add_argument('--lead', type=float, default=0.5, metavar='S',
                   help='start the move this long (plant time) after the newest joint state '
                   '(default 0.5 s; longer for a plant running faster than real time)')
    p.add_argument('--use-sim-time', action='store_true',
                   help='--record: log times from /clock (a lockstep or freerun plant)')
    p.set_defaults(func=run)


def _positive(value: float, flag: str, high: float, unit: str, zero_ok: bool = False) -> None:
    ok = math.isfinite(value) and (value >= 0 if zero_ok else value > 0) and value <= high
    if not ok:
        low = '[0' if zero_ok else '(0'
        raise ConfigError(f'{flag} {value:g}: expected a value in {low}, {high:g}] {unit}')


def check_args(args: argparse.Namespace) -> None:
    _positive(args.discovery_timeout, '--discovery-timeout', 3600.0, 's')
    _positive(args.start_tolerance, '--start-tolerance', 1.0, 'rad')
    _positive(args.threshold, '--threshold', 1e4, 'µε', zero_ok=True)
    _positive(args.hold, '--hold', 60.0, 's')
    _positive(args.settle_timeout, '--settle-timeout', 3600.0, 's')
    _positive(args.lead, '--lead', 60.0, 's')
    if args.record and Path(args.record).exists():
        raise ConfigError(f'--record {args.record}: already exists (bags are never '
                          'overwritten)')


def settle_threshold(plant, requested: float) -> float:
    """--threshold, or the default: 1 µε, at least NOISE_FACTOR gauge noise std."""
    if requested > 0:
        return requested
    noise = max((c.noise_std for c in plant.gauge_channels), default=0.0)
    return max(DEFAULT_THRESHOLD, NOISE_FACTOR * noise)


def run(args: argparse.Namespace) -> int:
    from flexarm_nodes.models.registry import build_plant
    from flexarm_nodes.offline.trajectory_file import controller_limits, load

    check_args(args)
    plan = load(args.file)
    plant = build_plant(plan.robot)
    from flexarm_nodes.cli.execute_client import ExecuteOptions, ExecuteSession

    opts = ExecuteOptions(namespace=args.namespace, discovery_timeout=args.discovery_timeout,
                          start_tolerance=args.start_tolerance,
                          threshold=settle_threshold(plant, args.threshold), hold=args.hold,
                          settle_timeout=args.settle_timeout, lead=args.lead,
                          record=Path(args.record) if args.record else None,
                          record_sim_time=bool(args.use_sim_time))
    print(f'{args.file}: {plan.method} move for {plan.robot}, {len(plan.trajectory.times)} '
          f'points, {plan.duration:.3f} s', flush=True)
    session = ExecuteSession(plan, controller_limits(plant), plant.gauge_names, opts,
                             say=lambda text: print(text, flush=True))
    return session.run()
