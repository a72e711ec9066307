"""When does elasticity-aware planning pay off on tudora3? (flexarm_studies/aware_payoff.py)

[EAMPC] experiment 3 with the whole cascade in one process, over elbow angle q3, payload,
strain-feedback gains, metric and β: the isolated plane-1 decay time T₁₀ and the move's total
vibration, aware vs conventional. Writes the rows (``aware_payoff.csv``) and the Markdown
table (``aware_payoff_table.md``) to --out and the map (``img/aware_payoff.png``) under it,
and prints the table. ``--render CSV`` redraws table and map from saved rows (no runs).

Usage: .venv/bin/python bench/aware_payoff_study.py [--out docs] [--quick] [--duration S]
       .venv/bin/python bench/aware_payoff_study.py --render docs/aware_payoff.csv
(--quick: q3 = π/2, payload 0.3 kg, Table 1 scheduled, geometric and model β = 1.5.)
"""
from __future__ import annotations

import argparse
import csv
import math
import sys
import time
from pathlib import Path

from flexarm_nodes.cli.progress_bar import ProgressBar
from flexarm_studies import aware_payoff as ap

Q3 = (0.0, math.pi / 4, math.pi / 2)
PAYLOADS = (0.0, 0.3, 1.0)
PLANNERS = (ap.Planner('geometric', 1.5), ap.Planner('geometric', 3.0),
            ap.Planner('model', 1.5), ap.Planner('model', 3.0))


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument('--out', default='docs', help='folder for the table; the PNG goes to '
                   'OUT/img (default docs)')
    p.add_argument('--duration', type=float, default=13.0, help='sim seconds per run '
                   '(default 13: the move takes 7.5–10 s)')
    p.add_argument('--quick', action='store_true', help='one case group only')
    p.add_argument('--render', metavar='CSV', default='',
                   help='redraw table and map from rows saved by an earlier run')
    p.add_argument('--note', default='', help='text for the table\'s header comment')
    args = p.parse_args(argv)
    if not 3.0 <= args.duration <= 60.0:
        print(f'aware_payoff_study: --duration {args.duration} s: must be in [3, 60]',
              file=sys.stderr)
        return 2
    out = Path(args.out)
    (out / 'img').mkdir(parents=True, exist_ok=True)
    if args.render:
        try:
            rows = read_rows(Path(args.render))
        except (OSError, KeyError, ValueError) as err:
            print(f'aware_payoff_study: --render {args.render}: {err}', file=sys.stderr)
            return 2
        return _write(rows, args, out, math.nan)
    if args.quick:
        cases = ap.grid([math.pi / 2], [0.3], ['scheduled'], [PLANNERS[0], PLANNERS[2]])
    else:
        cases = ap.grid(Q3, PAYLOADS, ap.GAINS, PLANNERS)
    bar = ProgressBar(len(cases), 'cases')
    t0 = time.monotonic()
    rows = ap.run_study(cases, args.duration, progress=bar.update)
    bar.close()
    write_rows(rows, out / 'aware_payoff.csv')
    return _write(rows, args, out, time.monotonic() - t0)


def _write(rows: list[ap.Row], args, out: Path, wall: float) -> int:
    text = table(rows, args, wall)
    (out / 'aware_payoff_table.md').write_text(text)
    plot_map(rows, out / 'img' / 'aware_payoff.png', args.duration)
    print(text)
    print(f'written: {out / "aware_payoff_table.md"}, {out / "img" / "aware_payoff.png"} '
          f'({len(rows)} cases)')
    return 0


FIELDS = ('q3', 'payload', 'gains', 'metric', 'beta', 'decay_s', 'decay_rate', 'hit_peak',
          'vibration_rms', 'motion_rms', 'reach_s', 'q2_min', 'q2_max')


def write_rows(rows: list[ap.Row], path: Path) -> None:
    with path.open('w', newline='') as f:
        w = csv.writer(f)
        w.writerow(FIELDS)
        for r in rows:
            c = r.case
            w.writerow([c.q3, c.payload, c.gains, c.planner.metric, c.planner.beta,
                        r.decay_s, r.decay_rate, r.hit_peak, r.vibration_rms, r.motion_rms,
                        r.reach_s, r.q2_min, r.q2_max])


def read_rows(path: Path) -> list[ap.Row]:
    with path.open(newline='') as f:
        rows = []
        for d in csv.DictReader(f):
            case = ap.Case(float(d['q3']), float(d['payload']), d['gains'],
                           ap.Planner(d['metric'], float(d['beta'])))
            rows.append(ap.Row(case, *(float(d[k]) for k in FIELDS[5:])))
    return rows


def _conventional(rows: list[ap.Row]) -> dict:
    return {(r.case.q3, r.case.payload, r.case.gains): r for r in rows
            if r.case.planner == ap.CONVENTIONAL}


def _f(x: float, digits: int = 2) -> str:
    return 'never' if math.isinf(x) else ('—' if math.isnan(x) else f'{x:.{digits}f}')


def decay_ratio(r: ap.Row, c: ap.Row, duration: float) -> tuple[float, str]:
    """(value for the map, text) of T₁₀ aware / conventional; a conventional run that never
    decays gives the bound T₁₀ / duration ('< x')."""
    if math.isinf(c.decay_s) and math.isfinite(r.decay_s):
        bound = r.decay_s / duration
        return bound, f'<{bound:.2f}'
    x = ap.ratio(r.decay_s, c.decay_s)
    return x, _f(x)


def _sigma(r: ap.Row) -> str:
    # σ = 0 with a finite T₁₀: the hit died out within one window (no slope to fit)
    return '—' if r.decay_rate == 0 and math.isfinite(r.decay_s) else _f(r.decay_rate)


def table(rows: list[ap.Row], args, wall: float) -> str:
    conv = _conventional(rows)
    how = (f'--render {args.render}' if args.render else
           f'--duration {args.duration:g}{" --quick" if args.quick else ""}')
    lines = [f'<!-- written by: .venv/bin/python bench/aware_payoff_study.py {how} '
             f'({len(rows)} cases{"" if math.isnan(wall) else f", {wall:.0f} s wall"})'
             f'{"; " + args.note if args.note else ""} -->',
             '| q3 [rad] | payload [kg] | strain feedback | planner | T₁₀ [s] | σ [1/s] | '
             'T₁₀ ratio | vibration RMS [µε] | ratio | motion-only RMS [µε] | reach [s] | '
             'q2 max [rad] |',
             '|---|---|---|---|---|---|---|---|---|---|---|---|']
    for r in rows:
        c = conv[(r.case.q3, r.case.payload, r.case.gains)]
        aware = r.case.planner != ap.CONVENTIONAL
        lines.append(
            f'| {r.case.q3:.2f} | {r.case.payload:g} | {r.case.gains} | {r.case.planner.label} '
            f'| {_f(r.decay_s)} | {_sigma(r)} | '
            f'{decay_ratio(r, c, args.duration)[1] if aware else ""} | {_f(r.vibration_rms)} | '
            f'{_f(ap.ratio(r.vibration_rms, c.vibration_rms)) if aware else ""} | '
            f'{_f(r.motion_rms)} | {_f(r.reach_s)} | {_f(r.q2_max)} |')
    return '\n'.join(lines) + '\n'


def plot_map(rows: list[ap.Row], path: Path, duration: float) -> None:
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    import numpy as np
    from matplotlib.colors import LogNorm

    conv = _conventional(rows)
    groups = sorted({(r.case.payload, r.case.q3) for r in rows})
    cols = []
    for r in rows:
        key = (r.case.gains, r.case.planner)
        if r.case.planner != ap.CONVENTIONAL and key not in cols:
            cols.append(key)
    figs = {'T₁₀ aware / conventional (isolated plane-1 decay; <x: conventional never '
            'decayed, bound T₁₀/run)': 'decay_s',
            'vibration RMS aware / conventional (both gauges, hit run)': 'vibration_rms'}
    fig, axes = plt.subplots(1, 2, figsize=(18, 0.55 * len(groups) + 3.2))
    for ax, (title, attr) in zip(np.atleast_1d(axes), figs.items()):
        m = np.full((len(groups), len(cols)), np.nan)
        labels = {}
        for r in rows:
            if r.case.planner == ap.CONVENTIONAL:
                continue
            c = conv[(r.case.q3, r.case.payload, r.case.gains)]
            ij = (groups.index((r.case.payload, r.case.q3)),
                  cols.index((r.case.gains, r.case.planner)))
            if attr == 'decay_s':
                m[ij], labels[ij] = decay_ratio(r, c, duration)
            else:
                m[ij] = ap.ratio(r.vibration_rms, c.vibration_rms)
                labels[ij] = _f(m[ij])
        im = ax.imshow(np.clip(m, 0.25, 4.0), cmap='RdBu_r',
                       norm=LogNorm(vmin=0.25, vmax=4.0), aspect='auto')
        for (i, j), text in labels.items():
            ax.text(j, i, text, ha='center', va='center', fontsize=6.5)
        for x in range(4, len(cols), 4):       # one block of planners per gain setting
            ax.axvline(x - 0.5, color='k', lw=0.8)
        ax.set_xticks(range(len(cols)))
        ax.set_xticklabels([f'{g}\n{p.label}' for g, p in cols], rotation=90, fontsize=7)
        ax.set_yticks(range(len(groups)))
        ax.set_yticklabels([f'm={m_:g} kg, q3={q3:.2f}' for m_, q3 in groups], fontsize=8)
        ax.set_title(title, fontsize=9)
        bar = fig.colorbar(im, ax=ax, fraction=0.04, label='ratio (< 1: aware better)')
        bar.set_ticks([0.25, 0.5, 1.0, 2.0, 4.0])
        bar.set_ticklabels(['≤ 0.25', '0.5', '1', '2', '≥ 4'])
        bar.minorticks_off()
    fig.suptitle('[EAMPC] experiment 3 on tudora3, full cascade in-process: where the '
                 'elasticity-aware planner pays off (blue)', fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


if __name__ == '__main__':
    sys.exit(main())
