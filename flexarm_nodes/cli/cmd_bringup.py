"""`flexarm bringup SCENARIO [--out DIR]`: start a scenario's nodes, stop them together.

Starts every node entry as its own process (runtime/launcher.py: venv python, flexarm's ROS
environment defaults, own session), sends the scenario's timed goals and disturbances, and
stops all of them after `duration` wall seconds, on Ctrl-C, or as soon as one exits on its
own. `--record` adds a recorder writing DIR/bag; `--until-reached` ends the run once the
planner reports the goal reached (`--timeout` wall seconds at most); `--param
NODE.KEY=VALUE` overrides one node parameter (e.g. mpc_planner.beta=0). Exit code 0 when
every node ran until stopped (and the goal was reached when waited for), 1 if a node failed
or the goal was not reached, 2 for a bad scenario file or option (also when a node refuses
its parameters at start: it exits with code 2, and its one-line reason is printed).
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path


def register(sub) -> None:
    p = sub.add_parser('bringup', help='start the nodes of a scenario file',
                       description=__doc__.splitlines()[0])
    p.add_argument('scenario', metavar='SCENARIO',
                   help='scenario name in config/scenarios or a YAML path')
    p.add_argument('--out', metavar='DIR', help='write node logs to DIR/logs (and the bag '
                   'to DIR/bag; default: a temporary directory)')
    p.add_argument('--duration', type=float, metavar='S',
                   help="override the scenario's duration [s] (0 = until Ctrl-C)")
    p.add_argument('--param', action='append', default=[], metavar='NODE.KEY=VALUE',
                   help='override a node parameter, e.g. mpc_planner.beta=0 (repeatable)')
    p.add_argument('--record', action='store_true', help='record every topic to DIR/bag')
    p.add_argument('--until-reached', action='store_true',
                   help='stop once the planner reports the (last) goal reached; exit 1 if '
                   'it is not reached within --timeout')
    p.add_argument('--timeout', type=float, default=0.0, metavar='S',
                   help='--until-reached: give up after S wall seconds (default: duration)')
    p.add_argument('--settle', type=float, default=0.0, metavar='S',
                   help='--until-reached: keep running S wall seconds after reaching')
    p.set_defaults(func=run)


def check_scenario(sc) -> None:
    """Raise ConfigError (one line) for what would fail only once the processes run: a node
    that is not a flexarm node module, a robot that is not there or not YAML."""
    import importlib.util

    from flexarm_nodes.errors import ConfigError
    from flexarm_nodes.models.spec import load_robot_fields

    for entry in sc.nodes:
        if importlib.util.find_spec(f'flexarm_nodes.nodes.{entry.node}') is None:
            raise ConfigError(f'{sc.path.name}: node {entry.node!r}: no module '
                              f'flexarm_nodes.nodes.{entry.node}')
    robots = {sc.robot} | {e.params['robot'] for e in sc.nodes
                           if isinstance(e.params.get('robot'), str)}
    for robot in sorted(robots):
        try:
            load_robot_fields(robot)
        except ConfigError as err:
            raise ConfigError(f'{sc.path.name}: {err}') from None


def run(args: argparse.Namespace) -> int:
    import tempfile

    from flexarm_nodes.cli.scenario_run import run_scenario
    from flexarm_nodes.errors import ConfigError
    from flexarm_nodes.scenarios.overrides import apply_overrides
    from flexarm_nodes.scenarios.schema import load_scenario

    sc = apply_overrides(load_scenario(args.scenario), args.param)
    check_scenario(sc)
    duration = sc.duration if args.duration is None else args.duration
    if not duration >= 0:
        raise ConfigError(f'--duration {args.duration}: must be >= 0 s')
    for name in ('timeout', 'settle'):
        if not getattr(args, name) >= 0:
            raise ConfigError(f'--{name} {getattr(args, name)}: must be >= 0 s')
    out = Path(args.out) if args.out else Path(tempfile.mkdtemp(prefix='flexarm-bringup-'))
    if args.record and (out / 'bag').exists():
        raise ConfigError(f'--out {out}: {out / "bag"} exists (choose a new folder)')
    res = run_scenario(sc, out, duration, record=args.record,
                       until_reached=args.until_reached, settle=args.settle,
                       timeout=args.timeout)
    if res.reason and res.code:
        print(f'flexarm bringup: {res.reason}', file=sys.stderr)
    if res.bag is not None:
        print(f'bag: {res.bag}')
    return res.code
