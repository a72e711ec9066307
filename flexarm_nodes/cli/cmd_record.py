"""`flexarm record`: record topics to a rosbag2 MCAP bag until Ctrl-C / SIGTERM."""
from __future__ import annotations

import argparse
from pathlib import Path

from flexarm_nodes.bag.recording import compile_regex
from flexarm_nodes.errors import ConfigError


def register(sub) -> None:
    p = sub.add_parser('record', help='record topics to an MCAP bag (rosbag2 format)',
                       description='Record every topic (or the selected ones; topics that '
                       'appear later are picked up) until SIGINT/SIGTERM, which finalise the '
                       'bag. After a SIGKILL run `flexarm bag recover DIR`.')
    p.add_argument('--out', metavar='DIR', default='',
                   help='bag directory to create (must not exist); default '
                   'flexarm_<date>-<time>')
    p.add_argument('-e', '--regex', default='', metavar='REGEX',
                   help='record only topics matching REGEX (re.search)')
    p.add_argument('-x', '--exclude', default='', metavar='REGEX',
                   help='do not record topics matching REGEX')
    p.add_argument('--max-size', type=int, default=0, metavar='B',
                   help='split files at B bytes (0 = never)')
    p.add_argument('--max-duration', type=float, default=0.0, metavar='S',
                   help='split files every S seconds of log time (0 = never)')
    p.add_argument('--namespace', default='/flexarm', help='namespace of the recorder node')
    p.add_argument('--use-sim-time', action='store_true',
                   help='log times from /clock (sim time) instead of the wall clock')
    p.set_defaults(func=run)


def check_args(args: argparse.Namespace) -> None:
    """Raise ConfigError for bad options before anything starts."""
    if args.out and Path(args.out).exists():
        raise ConfigError(f'--out {args.out}: already exists (bags are never overwritten)')
    if args.max_size < 0:
        raise ConfigError(f'--max-size {args.max_size}: must be >= 0 bytes')
    if not args.max_duration >= 0.0 or args.max_duration == float('inf'):
        raise ConfigError(f'--max-duration {args.max_duration}: must be finite and >= 0 s')
    compile_regex(args.regex, '-e')
    compile_regex(args.exclude, '-x')


def run(args: argparse.Namespace) -> int:
    check_args(args)
    from rclpy.parameter import Parameter

    from flexarm_nodes.cli.node_command import run_node_command
    from flexarm_nodes.nodes import recorder

    overrides = [Parameter('out', value=args.out),
                 Parameter('include_regex', value=args.regex),
                 Parameter('exclude_regex', value=args.exclude),
                 Parameter('max_bytes', value=int(args.max_size)),
                 Parameter('max_duration', value=float(args.max_duration))]
    return run_node_command(recorder.main, 'flexarm-record', args.namespace, args.use_sim_time,
                            overrides)
