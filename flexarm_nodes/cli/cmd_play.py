"""`flexarm play BAG`: republish a bag with its recorded timing."""
from __future__ import annotations

import argparse
import math

from flexarm_nodes.bag.playback import parse_remaps
from flexarm_nodes.bag.recording import compile_regex
from flexarm_nodes.errors import ConfigError


def register(sub) -> None:
    p = sub.add_parser('play', help='play a bag back (serialized, recorded timing)',
                       description='Republish the serialized messages of a bag with the '
                       'recorded timing scaled by --rate. Pause/resume with `flexarm param set '
                       '/flexarm/player paused true|false`.')
    p.add_argument('bag', metavar='BAG', help='bag directory or bare .mcap file')
    p.add_argument('--rate', type=float, default=1.0, help='speed factor (default 1)')
    p.add_argument('--loop', action='store_true', help='restart after the last message')
    p.add_argument('--start-offset', type=float, default=0.0, metavar='S',
                   help='skip the first S seconds of the bag')
    p.add_argument('-e', '--regex', default='', metavar='REGEX', help='play only matching')
    p.add_argument('-x', '--exclude', default='', metavar='REGEX', help='skip matching')
    p.add_argument('--remap', action='append', default=[], metavar='FROM:=TO',
                   help='rename a topic (repeatable); a relative FROM matches the tail')
    p.add_argument('--clock', action='store_true', help='publish /clock (recorded times)')
    p.add_argument('--wait-for-subscribers', type=float, default=0.0, metavar='S',
                   help='wait up to S s for a subscriber on every topic before starting')
    p.add_argument('--namespace', default='/flexarm', help='namespace of the player node')
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    if not (args.rate > 0 and math.isfinite(args.rate)) or args.rate > 1000:
        raise ConfigError(f'--rate {args.rate}: must be in (0, 1000]')
    if not (args.start_offset >= 0 and math.isfinite(args.start_offset)):
        raise ConfigError(f'--start-offset {args.start_offset}: must be finite and >= 0 s')
    compile_regex(args.regex, '-e')
    compile_regex(args.exclude, '-x')
    parse_remaps(args.remap)
    from flexarm_nodes.bag.errors import BagError
    from flexarm_nodes.bag.reader import BagReader

    try:
        BagReader(args.bag)
    except BagError as err:
        raise ConfigError(str(err)) from None
    from rclpy.parameter import Parameter

    from flexarm_nodes.nodes import player

    overrides = [Parameter('bag', value=str(args.bag)), Parameter('rate', value=args.rate),
                 Parameter('loop', value=bool(args.loop)),
                 Parameter('start_offset', value=float(args.start_offset)),
                 Parameter('include_regex', value=args.regex),
                 Parameter('exclude_regex', value=args.exclude),
                 Parameter('remaps', value=','.join(args.remap)),
                 Parameter('clock', value=bool(args.clock)),
                 Parameter('wait_for_subscribers', value=float(args.wait_for_subscribers))]
    return player.main(['flexarm-play', '--ros-args', '-r', f'__ns:={args.namespace}'],
                       overrides)
