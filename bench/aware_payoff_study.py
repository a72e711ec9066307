"""When does elasticity-aware planning pay off on tudora3? (flexarm_studies/aware_payoff.py)

[EAMPC] experiment 3 with the whole cascade in one process, over elbow angle q3, payload,
strain-feedback gains, metric and β: the isolated plane-1 decay time T₁₀ and the move's total
vibration, aware vs conventional. Writes the Markdown table (``aware_payoff_table.md``) to
--out and the map (``img/aware_payoff.png``) under it; prints one summary line per case
group.

Usage: .venv/bin/python bench/aware_payoff_study.py [--out docs] [--quick] [--duration S]
(--quick: q3 = π/2, payload 0.3 kg, Table 1 scheduled, β = 1.5 only.)
"""
from __future__ import annotations

import argparse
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
    args = p.parse_args(argv)
    if not 3.0 <= args.duration <= 60.0:
        print(f'aware_payoff_study: --duration {args.duration} s: must be in [3, 60]',
              file=sys.stderr)
        return 2
    if args.quick:
        cases = ap.grid([math.pi / 2], [0.3], ['scheduled'], [PLANNERS[0], PLANNERS[2]])
    else:
        cases = ap.grid(Q3, PAYLOADS, ap.GAINS, PLANNERS)
    out = Path(args.out)
    (out / 'img').mkdir(parents=True, exist_ok=True)
    bar = ProgressBar(len(cases), 'cases')
    t0 = time.monotonic()
    rows = ap.run_study(cases, args.duration, progress=bar.update)
    bar.close()
    wall = time.monotonic() - t0
    text = table(rows, args, wall)
    (out / 'aware_payoff_table.md').write_text(text)
    plot_map(rows, out / 'img' / 'aware_payoff.png')
    print(text)
    print(f'written: {out / "aware_payoff_table.md"}, {out / "img" / "aware_payoff.png"} '
          f'({len(cases)} cases, {wall:.0f} s wall)')
    return 0


def _conventional(rows: list[ap.Row]) -> dict:
    return {(r.case.q3, r.case.payload, r.case.gains): r for r in rows
            if r.case.planner == ap.CONVENTIONAL}


def _f(x: float, digits: int = 2) -> str:
    return 'never' if math.isinf(x) else ('—' if math.isnan(x) else f'{x:.{digits}f}')


def table(rows: list[ap.Row], args, wall: float) -> str:
    conv = _conventional(rows)
    lines = ['<!-- written by: .venv/bin/python bench/aware_payoff_study.py '
             f'--duration {args.duration:g}{" --quick" if args.quick else ""} '
             f'({len(rows)} cases, {wall:.0f} s wall) -->',
             '| q3 [rad] | payload [kg] | strain feedback | planner | T₁₀ [s] | σ [1/s] | '
             'T₁₀ ratio | vibration RMS [µε] | ratio | motion-only RMS [µε] | reach [s] | '
             'q2 max [rad] |',
             '|---|---|---|---|---|---|---|---|---|---|---|---|']
    for r in rows:
        c = conv[(r.case.q3, r.case.payload, r.case.gains)]
        aware = r.case.planner != ap.CONVENTIONAL
        lines.append(
            f'| {r.case.q3:.2f} | {r.case.payload:g} | {r.case.gains} | {r.case.planner.label} '
            f'| {_f(r.decay_s)} | {_f(r.decay_rate)} | '
            f'{_f(ap.ratio(r.decay_s, c.decay_s)) if aware else ""} | {_f(r.vibration_rms)} | '
            f'{_f(ap.ratio(r.vibration_rms, c.vibration_rms)) if aware else ""} | '
            f'{_f(r.motion_rms)} | {_f(r.reach_s)} | {_f(r.q2_max)} |')
    return '\n'.join(lines) + '\n'


def plot_map(rows: list[ap.Row], path: Path) -> None:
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
    figs = {'T₁₀ aware / conventional (isolated plane-1 decay)': 'decay_s',
            'vibration RMS aware / conventional (both gauges, hit run)': 'vibration_rms'}
    fig, axes = plt.subplots(1, 2, figsize=(15, 0.55 * len(groups) + 3.2))
    for ax, (title, attr) in zip(np.atleast_1d(axes), figs.items()):
        m = np.full((len(groups), len(cols)), np.nan)
        for r in rows:
            if r.case.planner == ap.CONVENTIONAL:
                continue
            c = conv[(r.case.q3, r.case.payload, r.case.gains)]
            m[groups.index((r.case.payload, r.case.q3)),
              cols.index((r.case.gains, r.case.planner))] = ap.ratio(getattr(r, attr),
                                                                     getattr(c, attr))
        im = ax.imshow(np.clip(m, 0.25, 4.0), cmap='RdBu_r',
                       norm=LogNorm(vmin=0.25, vmax=4.0), aspect='auto')
        for i in range(m.shape[0]):
            for j in range(m.shape[1]):
                if np.isfinite(m[i, j]):
                    ax.text(j, i, f'{m[i, j]:.2f}', ha='center', va='center', fontsize=7)
        ax.set_xticks(range(len(cols)))
        ax.set_xticklabels([f'{g}\n{p.label}' for g, p in cols], rotation=90, fontsize=7)
        ax.set_yticks(range(len(groups)))
        ax.set_yticklabels([f'm={m_:g} kg, q3={q3:.2f}' for m_, q3 in groups], fontsize=8)
        ax.set_title(title, fontsize=9)
        fig.colorbar(im, ax=ax, fraction=0.04, label='ratio (< 1: aware better)')
    fig.suptitle('[EAMPC] experiment 3 on tudora3, full cascade in-process: where the '
                 'elasticity-aware planner pays off (blue)', fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


if __name__ == '__main__':
    sys.exit(main())
