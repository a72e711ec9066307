"""The few lines `flexarm sweep` prints about a result table (rows of
flexarm_studies.sweep_tasks.run_task), per kind."""
from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from flexarm_nodes.offline.sweep_spec import MOVES, SweepKind


def _finite(xs) -> np.ndarray:
    a = np.asarray([float(x) for x in xs], dtype=float)
    return a[np.isfinite(a)]


def _ga_restarts(rows: Sequence[dict]) -> list[str]:
    ratio = np.array([r['fitness_ratio'] for r in rows])
    best = rows[int(np.argmin(ratio))]
    out = [f'{len(rows)} GA restarts: fitness / quintic best {best["fitness_ratio"]:.4f} '
           f'(restart {best["restart"]}, seed {best["seed"]}), median '
           f'{float(np.median(ratio)):.4f}, worst {float(np.max(ratio)):.4f}; '
           f'{sum(bool(r["feasible"]) for r in rows)}/{len(rows)} within the acceleration limit']
    s = _finite(r['settling_s'] for r in rows)
    if s.size:
        out.append(f'settling to 1 µε after the move [s]: best {s.min():.2f}, median '
                   f'{float(np.median(s)):.2f}, worst {s.max():.2f}')
    return out


def _delay_map(rows: Sequence[dict]) -> list[str]:
    best = min(rows, key=lambda r: r['rms_ratio'])
    out = [f'{len(rows)} points: lowest RMS ratio {best["rms_ratio"]:.4f} at h = '
           f'{best["delay"]}, Q0 = {best["q0"]:g}, R = {best["r"]:g} (peak |V| '
           f'{best["peak_voltage"]:.1f} V)']
    by_h = {}
    for r in rows:
        by_h[r['delay']] = min(by_h.get(r['delay'], math.inf), r['rms_ratio'])
    out.append('lowest RMS ratio per delay: ' + ', '.join(
        f'h={h}: {v:.4f}' for h, v in sorted(by_h.items())))
    return out


def _model_error(rows: Sequence[dict]) -> list[str]:
    f = np.array([r['frequency_factor'] for r in rows])
    out = [f'{len(rows)} draws: frequency factor {f.min():.3f} .. {f.max():.3f}, first mode '
           f'{min(r["first_frequency_hz"] for r in rows):.3f} .. '
           f'{max(r["first_frequency_hz"] for r in rows):.3f} Hz']
    moves = [m for m in MOVES if f'{m}_residual_energy' in rows[0]]
    for m in moves:
        e = np.array([r[f'{m}_residual_energy'] for r in rows])
        line = (f'{m}: residual energy [J·s] median {float(np.median(e)):.3e}, 90th percentile '
                f'{float(np.percentile(e, 90)):.3e}, worst {e.max():.3e}')
        s = _finite(r[f'{m}_settling_s'] for r in rows)
        if s.size:
            line += f'; settling [s] median {float(np.median(s)):.2f}, worst {s.max():.2f}'
        n_inf = sum(1 for r in rows if r[f'{m}_settling_s'] == math.inf)
        if n_inf:
            line += f' ({n_inf} not settled within the horizon)'
        out.append(line)
    if len(moves) == 2:
        wins = sum(r['ga_residual_energy'] < r['quintic_residual_energy'] for r in rows)
        out.append(f'the GA move leaves less residual energy than the quintic in {wins}/'
                   f'{len(rows)} draws')
    return out


_SUMMARY = {SweepKind.GA_RESTARTS: _ga_restarts, SweepKind.DELAY_MAP: _delay_map,
            SweepKind.MODEL_ERROR: _model_error}


def summary_lines(kind: SweepKind, rows: Sequence[dict]) -> list[str]:
    """Human-readable lines about `rows` (empty for no rows)."""
    return _SUMMARY[kind](rows) if rows else []
