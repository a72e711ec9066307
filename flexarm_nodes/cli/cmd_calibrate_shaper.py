"""`flexarm calibrate-shaper MODES.yaml [--out DIR] [--band 0.2]`: input shapers (ZV, ZVD,
EI, 2-hump EI) at the identified modes, scored on remaining vibration against frequency error
and added move time; a table, a recommendation and a PNG (docs/offline.md)."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import yaml

from flexarm_nodes.offline.errors import ShaperError

PNG_NAME = 'shaper_calibration.png'


def register(sub) -> None:
    p = sub.add_parser('calibrate-shaper', help='compare input shapers at identified modes',
                       description='For the modes of a `flexarm identify` YAML (the same mode '
                       'seen by several gauges or poses merged within 5 %): ZV, ZVD, EI and '
                       '2-hump EI shapers convolved over the modes; remaining vibration (% of '
                       'unshaped) over ±BAND frequency error, the worst case within ±10 % and '
                       '±BAND, the added move time, a recommendation and a PNG.')
    p.add_argument('modes', metavar='MODES.yaml', help='the YAML `flexarm identify` writes')
    p.add_argument('--out', metavar='DIR', default='',
                   help=f'where {PNG_NAME} goes (default: beside MODES.yaml)')
    p.add_argument('--band', type=float, default=0.2, metavar='FRACTION',
                   help='frequency error range ± (fraction, 0.1 .. 0.9; default 0.2)')
    p.add_argument('--vtol', type=float, default=0.05, metavar='FRACTION',
                   help='EI tolerated vibration (fraction, 0.01 .. 0.1; default 0.05)')
    p.set_defaults(func=run)


def load_modes(path: str):
    """The distinct modes of the YAML at `path`; raises ShaperError (one line)."""
    from flexarm_nodes.offline.shaper_modes import distinct_modes, identified_modes

    try:
        doc = yaml.safe_load(Path(path).read_text())
    except OSError as err:
        raise ShaperError(f'{path}: {err.strerror or err}') from err
    except yaml.YAMLError as err:
        mark = getattr(err, 'problem_mark', None)
        where = f' (line {mark.line + 1})' if mark is not None else ''
        raise ShaperError(f'{path}: not valid YAML{where}') from err
    try:
        return distinct_modes(identified_modes(doc))
    except ShaperError as err:
        raise ShaperError(f'{path}: {err}') from err


def run(args: argparse.Namespace) -> int:
    from flexarm_nodes.cli.shaper_plot import write_calibration_png
    from flexarm_nodes.offline.shaper_calibration import calibrate

    prog = 'flexarm calibrate-shaper'
    if not 0.1 <= args.band <= 0.9:
        print(f'{prog}: --band {args.band:g} outside [0.1, 0.9]', file=sys.stderr)
        return 2
    out = Path(args.out) if args.out else Path(args.modes).resolve().parent
    if args.out and out.exists() and not out.is_dir():
        print(f'{prog}: --out {out}: exists and is not a directory', file=sys.stderr)
        return 2
    try:
        modes = load_modes(args.modes)
        cal = calibrate(modes, band=args.band, vtol=args.vtol)
    except ShaperError as err:
        print(f'{prog}: {err}', file=sys.stderr)
        return 2
    print('modes: ' + '; '.join(f'{m.frequency_hz:.4f} Hz zeta={m.damping_ratio:.4f}'
                                + (f' ({m.label})' if m.label else '') for m in modes))
    rb, b = cal.robust_band * 100, cal.band * 100
    print(f'{"shaper":10s} {"impulses":>8s} {"added [ms]":>10s} {"at 0 %":>8s} '
          f'{f"worst ±{rb:g} %":>13s} {f"worst ±{b:g} %":>13s}')
    for s in cal.scores:
        at0 = float(s.remaining[s.errors == 0.0][0])
        print(f'{s.name:10s} {s.shaper.times.size:8d} {s.added_s * 1000:10.1f} {at0:7.2f}% '
              f'{s.worst_robust:12.2f}% {s.worst_band:12.2f}%')
    print(f'recommended: {cal.recommended} ({cal.reason})')
    try:
        out.mkdir(parents=True, exist_ok=True)
        png = write_calibration_png(cal, out / PNG_NAME)
    except OSError as err:
        print(f'{prog}: --out {out}: {err.strerror or err}', file=sys.stderr)
        return 2
    print(f'written: {png}')
    return 0
