"""`flexarm bag info BAG` and `flexarm bag recover DIR`."""
from __future__ import annotations

import argparse
import sys

from flexarm_nodes.bag.errors import BagError


def register(sub) -> None:
    p = sub.add_parser('bag', help='inspect or repair bags',
                       description='Inspect (info) or repair (recover) a flexarm/rosbag2 bag.')
    bag_sub = p.add_subparsers(dest='bag_command', metavar='ACTION', parser_class=type(p))
    info = bag_sub.add_parser('info', help='topics, types, counts, rates, duration')
    info.add_argument('bag', metavar='BAG', help='bag directory or bare .mcap file')
    info.add_argument('--check', action='store_true',
                      help='also read every message, checking chunk CRCs and counts')
    info.set_defaults(func=run_info)
    rec = bag_sub.add_parser('recover', help='rebuild a finalised bag after a crash')
    rec.add_argument('dir', metavar='DIR', help='bag directory left by a killed recorder')
    rec.set_defaults(func=run_recover)
    p.set_defaults(func=lambda args: (p.print_help(), 2)[1])


def run_info(args: argparse.Namespace) -> int:
    from flexarm_nodes.bag.reader import BagReader, bag_info

    try:
        print(bag_info(args.bag).text())
        if args.check:
            counts = BagReader(args.bag).verify()
            print(f'check: all chunks valid, {sum(counts.values())} messages as in metadata')
    except BagError as err:
        print(f'flexarm bag info: {err}', file=sys.stderr)
        return 2
    return 0


def run_recover(args: argparse.Namespace) -> int:
    from flexarm_nodes.bag.recover import recover

    try:
        print(recover(args.dir).text())
    except BagError as err:
        print(f'flexarm bag recover: {err}', file=sys.stderr)
        return 2
    return 0
