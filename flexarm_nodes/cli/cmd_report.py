"""`flexarm report BAG [--compare BAG2] [--out DIR]`: metrics table, Markdown and PNG plots."""
from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from flexarm_nodes.bag.errors import BagError


def register(sub) -> None:
    p = sub.add_parser('report', help='metrics and plots of a recorded run',
                       description='Settling time, residual peak and RMS per strain channel, '
                       'RMS ratio against a second run, controllability, MPC solve times, '
                       'watchdog/rejection events; terminal table, report.md and PNG plots.')
    p.add_argument('bag', metavar='BAG', help='bag directory or bare .mcap file')
    p.add_argument('--compare', metavar='BAG2', default='', help='second run to compare')
    p.add_argument('--out', metavar='DIR', default='',
                   help='where report.md and the PNGs go (default <BAG>_report, without .mcap)')
    p.add_argument('--threshold', type=float, default=1.0, metavar='UE',
                   help='settling threshold in strain units (default 1 µε = 0.1 V)')
    p.add_argument('--accel-threshold', type=float, default=0.1, metavar='M/S2',
                   help='settling threshold of the tip accelerometer channels [m/s²] '
                   '(default 0.1: 5 noise standard deviations of ind6\'s flange IMU)')
    p.set_defaults(func=run)


def _fmt(x, unit='', digits=3) -> str:
    if x is None:
        return 'not settled'
    return f'{x:.{digits}f}{unit}'


def report_lines(label: str, m, other=None, other_label: str = '') -> list[str]:
    """Markdown lines of one run's metrics (with the RMS ratio when `other` is given)."""
    lines = [f'### {label}', '',
             f'- motion ends at {m.motion_end_s:.3f} s; record {m.duration_s:.3f} s', '']
    head = '| channel | settling time [s] | residual peak | RMS after motion | offset |'
    sep = '|---|---|---|---|---|'
    if other is not None:
        head += f' RMS ratio {other_label}/{label} |'
        sep += '---|'
    lines += [head, sep]
    by_name = {c.name: c for c in other.channels} if other is not None else {}
    for c in m.channels:
        row = (f'| {c.name} | {_fmt(c.settling_s)} | {c.residual_peak:.3f} | '
               f'{c.rms_after:.3f} | {c.offset:.3f} |')
        if other is not None:
            o = by_name.get(c.name)
            ratio = o.rms_after / c.rms_after if o and c.rms_after > 0 else math.nan
            row += f' {ratio:.3f} |'
        lines.append(row)
    lines.append('')
    if m.controllability_mean is not None:
        lines.append(f'- controllability |cos q2|: mean {m.controllability_mean:.3f}, '
                     f'min {m.controllability_min:.3f}')
    if m.solve_ms:
        s = m.solve_ms
        lines.append(f'- MPC solve time: n={int(s["n"])}, median {s["median_ms"]:.3f} ms, '
                     f'p95 {s["p95_ms"]:.3f} ms, max {s["max_ms"]:.3f} ms')
    else:
        lines.append('- MPC solve time: no solve-time values on status')
    lines.append(f'- watchdog/rejection events: {len(m.events)}')
    lines += [f'  - {e}' for e in m.events[:20]]
    lines.append('')
    return lines


def run(args: argparse.Namespace) -> int:
    from flexarm_nodes.cli.bag_series import load_run
    from flexarm_nodes.cli.report_plots import write_plots
    from flexarm_nodes.metrics.run_metrics import run_metrics

    if not (args.threshold > 0 and math.isfinite(args.threshold)):
        print(f'flexarm report: --threshold {args.threshold}: must be > 0', file=sys.stderr)
        return 2
    if not (args.accel_threshold > 0 and math.isfinite(args.accel_threshold)):
        print(f'flexarm report: --accel-threshold {args.accel_threshold}: must be > 0 m/s²',
              file=sys.stderr)
        return 2
    try:
        runs = [(Path(args.bag).name, load_run(args.bag))]
        if args.compare:
            runs.append((Path(args.compare).name, load_run(args.compare)))
    except BagError as err:
        print(f'flexarm report: {err}', file=sys.stderr)
        return 2
    if len(runs) == 2 and runs[0][0] == runs[1][0]:
        runs[1] = (runs[1][0] + ' (2)', runs[1][1])
    metrics = [run_metrics(d.strain, d.joints, d.velocity_reference, d.status,
                           args.threshold, d.tip_accel, args.accel_threshold)
               for _l, d in runs]
    bag = Path(str(args.bag).rstrip('/'))
    stem = bag.with_suffix('') if bag.suffix == '.mcap' and bag.is_file() else bag
    out = Path(args.out) if args.out else Path(str(stem) + '_report')
    if out.exists() and not out.is_dir():
        print(f'flexarm report: --out {out}: exists and is not a directory', file=sys.stderr)
        return 2
    try:
        pngs = write_plots(runs, out)
    except OSError as err:
        print(f'flexarm report: --out {out}: {err.strerror or err}', file=sys.stderr)
        return 2
    md = [f'# flexarm report: {runs[0][0]}' + (f' vs {runs[1][0]}' if len(runs) > 1 else ''),
          '', f'settling threshold {args.threshold:g} µε (strain), '
          f'{args.accel_threshold:g} m/s² (tip_accel)', '']
    md += report_lines(runs[0][0], metrics[0], metrics[1] if len(runs) > 1 else None,
                       runs[1][0] if len(runs) > 1 else '')
    if len(runs) > 1:
        md += report_lines(runs[1][0], metrics[1])
    md += ['## Plots', ''] + [f'![{p.stem}]({p.name})' for p in pngs] + ['']
    try:
        (out / 'report.md').write_text('\n'.join(md))
    except OSError as err:
        print(f'flexarm report: --out {out}: {err.strerror or err}', file=sys.stderr)
        return 2
    print('\n'.join(line for line in md if not line.startswith('![')))
    print(f'written: {out / "report.md"} and {len(pngs)} PNG(s) in {out}')
    return 0
