"""`flexarm identify BAG [--out FILE]`: modal frequency and damping per strain channel."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import yaml

from flexarm_nodes.bag.errors import BagError


def register(sub) -> None:
    p = sub.add_parser('identify', help='modal frequency and damping from a bag',
                       description='Identify natural frequency and damping ratio of every '
                       'strain channel from the free-decay segments of a recorded run (one '
                       'result per resting pose); writes YAML (schema in docs/bags.md).')
    p.add_argument('bag', metavar='BAG', help='bag directory or bare .mcap file')
    p.add_argument('--out', metavar='FILE', default='', help='write the YAML here')
    p.add_argument('--rest-speed', type=float, default=1e-3, metavar='RAD_S',
                   help='joints count as resting below this speed (default 1e-3 rad/s)')
    p.add_argument('--min-duration', type=float, default=1.0, metavar='S',
                   help='shortest free-decay segment used (default 1 s)')
    p.set_defaults(func=run)


def out_file_reason(out: str, bag: str) -> str | None:
    """Why the YAML cannot go to `out`, or None: a directory, a missing folder, or a file
    of the bag itself (a recorded bag is never written to)."""
    path, bag_dir = Path(out), Path(bag)
    if path.is_dir():
        return 'is a directory (give a file name)'
    if not path.parent.is_dir():
        return f'folder {path.parent} does not exist'
    inside = bag_dir.is_dir() and path.resolve().parent == bag_dir.resolve()
    if inside and (path.name == 'metadata.yaml' or path.suffix == '.mcap'):
        return f'is a file of the bag {bag} (bags are never overwritten)'
    return None


def run(args: argparse.Namespace) -> int:
    from flexarm_nodes.cli.bag_series import load_run
    from flexarm_nodes.metrics.modal_id import identify_modes, modes_yaml

    if not args.rest_speed > 0 or not args.min_duration > 0:
        print('flexarm identify: --rest-speed and --min-duration must be > 0', file=sys.stderr)
        return 2
    why = out_file_reason(args.out, args.bag) if args.out else None
    if why:
        print(f'flexarm identify: --out {args.out}: {why}', file=sys.stderr)
        return 2
    try:
        data = load_run(args.bag)
    except BagError as err:
        print(f'flexarm identify: {err}', file=sys.stderr)
        return 2
    if data.strain is None:
        print(f'flexarm identify: {args.bag}: no strain topic recorded', file=sys.stderr)
        return 2
    modes = identify_modes(data.strain, data.joints, rest_speed=args.rest_speed,
                           min_duration=args.min_duration)
    doc = modes_yaml(modes, str(args.bag))
    text = yaml.safe_dump(doc, sort_keys=False)
    if args.out:
        try:
            Path(args.out).write_text(text)
        except OSError as err:
            print(f'flexarm identify: --out {args.out}: {err.strerror or err}', file=sys.stderr)
            return 2
    for m in modes:
        q = ', '.join(f'{v:.3f}' for v in m.joint_positions)
        print(f'{m.channel:16s} q=[{q}]  f_n={m.frequency_hz:8.4f} Hz  '
              f'zeta={m.damping_ratio:.4f}  ({m.segments} segment(s), {m.duration:.1f} s)')
    if not modes:
        print('flexarm identify: no free-decay segment found', file=sys.stderr)
        return 1
    return 0
