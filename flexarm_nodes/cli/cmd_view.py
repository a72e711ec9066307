"""`flexarm view`: a live view in the Foxglove app (a Foxglove WebSocket server relaying the
graph's topics) until Ctrl-C / SIGTERM. docs/foxglove.md."""
from __future__ import annotations

import argparse

from flexarm_nodes.bag.recording import compile_regex
from flexarm_nodes.errors import ConfigError
from flexarm_nodes.view.relay import DEFAULT_HOST, DEFAULT_PORT, check_endpoint


def register(sub) -> None:
    p = sub.add_parser('view', help='live view in Foxglove (WebSocket server, no rosbridge)',
                       description='Serve every topic (or the selected ones; topics that '
                       'appear later are added) to the Foxglove app over the Foxglove '
                       'WebSocket protocol until SIGINT/SIGTERM. In Foxglove: Open '
                       'connection → Foxglove WebSocket → ws://localhost:8765.')
    p.add_argument('--host', default=DEFAULT_HOST,
                   help='address to listen on (default 127.0.0.1: this machine only; from '
                   'another machine use an ssh -L tunnel rather than another address)')
    p.add_argument('--port', type=int, default=DEFAULT_PORT,
                   help='TCP port (default 8765; 0 = any free port, logged)')
    p.add_argument('-e', '--regex', default='', metavar='REGEX',
                   help='relay only topics matching REGEX (re.search)')
    p.add_argument('-x', '--exclude', default='', metavar='REGEX',
                   help='do not relay topics matching REGEX')
    p.add_argument('--reliable', action='store_true',
                   help='subscribe reliably as `flexarm record` does (every sample; '
                   'publishers resend what the relay missed); default best effort for '
                   'volatile topics')
    p.add_argument('--nice', type=int, default=10, metavar='N',
                   help='run the relay N nice levels below the graph, as nice -n (default '
                   '10: the view yields the CPU to the control loop; 0 = leave it alone)')
    p.add_argument('--namespace', default='/flexarm', help='namespace of the relay node')
    p.add_argument('--use-sim-time', action='store_true',
                   help='log times from /clock (sim time) instead of the wall clock')
    p.set_defaults(func=run)


def check_args(args: argparse.Namespace) -> None:
    """Raise ConfigError for bad options before anything starts."""
    check_endpoint(args.host, args.port)
    if not 0 <= args.nice <= 19:
        raise ConfigError(f'--nice {args.nice}: out of range [0, 19]')
    compile_regex(args.regex, '-e')
    compile_regex(args.exclude, '-x')


def run(args: argparse.Namespace) -> int:
    check_args(args)
    from rclpy.parameter import Parameter

    from flexarm_nodes.cli.node_command import run_node_command
    from flexarm_nodes.nodes import foxglove_relay

    overrides = [Parameter('host', value=args.host), Parameter('port', value=int(args.port)),
                 Parameter('include_regex', value=args.regex),
                 Parameter('exclude_regex', value=args.exclude),
                 Parameter('reliable', value=bool(args.reliable)),
                 Parameter('niceness', value=int(args.nice))]
    return run_node_command(foxglove_relay.main, 'flexarm-view', args.namespace, args.use_sim_time,
                            overrides)
