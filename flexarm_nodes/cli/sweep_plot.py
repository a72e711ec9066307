"""The `flexarm sweep` PNG per kind (matplotlib, Agg backend), drawn from the result rows:

- ga_restarts: fitness / quintic fitness per restart (and the settling time, if run);
- delay_map: RMS ratio against the input delay h, one line per (Q0, R);
- model_error: residual vibration energy against the frequency factor per move, and the
  settling times' distribution per move (if run).
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from flexarm_nodes.offline.sweep_spec import MOVES, SweepKind


def _ga_restarts(fig, rows: Sequence[dict], title: str) -> None:
    settle = [r['settling_s'] for r in rows]
    has_s = any(math.isfinite(s) for s in settle)
    axes = fig.subplots(1, 2 if has_s else 1, squeeze=False)[0]
    x = np.arange(len(rows))
    ratio = [r['fitness_ratio'] for r in rows]
    axes[0].bar(x, ratio, color='C0')
    axes[0].axhline(1.0, color='k', ls=':', lw=0.8, label='quintic')
    axes[0].axhline(float(np.median(ratio)), color='C3', ls='--', lw=0.8, label='median')
    axes[0].set_xlabel('restart')
    axes[0].set_ylabel('best fitness / quintic fitness')
    axes[0].legend(fontsize=8)
    if has_s:
        axes[1].bar(x, settle, color='C2')
        axes[1].set_xlabel('restart')
        axes[1].set_ylabel('settling to 1 µε after the move [s]')
    for ax in axes:
        ax.grid(alpha=0.3)
    fig.suptitle(title or f'GA restarts ({len(rows)} seeds) on piezo_link', fontsize=10)


def _delay_map(fig, rows: Sequence[dict], title: str) -> None:
    ax = fig.subplots()
    curves: dict[tuple[float, float], list[tuple[int, float]]] = {}
    for r in rows:
        curves.setdefault((r['q0'], r['r']), []).append((r['delay'], r['rms_ratio']))
    for (q0, rr), pts in curves.items():
        pts.sort()
        ax.plot([p[0] for p in pts], [p[1] for p in pts], 'o-', label=f'Q0={q0:g}, R={rr:g}')
    ax.set_xlabel('input delay h [samples]')
    ax.set_ylabel('RMS ratio of the tip acceleration (controlled / off)')
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=2 if len(curves) > 6 else 1)
    ax.set_title(title or 'delay × Q0 × R map on fem_link (hybrid law)', fontsize=10)


def _model_error(fig, rows: Sequence[dict], title: str) -> None:
    moves = [m for m in MOVES if f'{m}_residual_energy' in rows[0]]
    has_s = any(math.isfinite(r[f'{m}_settling_s']) for r in rows for m in moves)
    axes = fig.subplots(1, 2 if has_s else 1, squeeze=False)[0]
    f = [r['frequency_factor'] for r in rows]
    for i, m in enumerate(moves):
        axes[0].scatter(f, [r[f'{m}_residual_energy'] for r in rows], s=14, color=f'C{i}',
                        label=m, alpha=0.8)
    axes[0].set_yscale('log')
    axes[0].set_xlabel('frequency factor of the true plant')
    axes[0].set_ylabel('residual vibration energy [J·s]')
    axes[0].legend(fontsize=8)
    if has_s:
        data = [[s for s in (r[f'{m}_settling_s'] for r in rows) if math.isfinite(s)]
                for m in moves]
        axes[1].hist(data, bins=min(20, max(5, len(rows) // 3)), label=moves,
                     color=[f'C{i}' for i in range(len(moves))])
        axes[1].set_xlabel('settling to 1 µε after the move [s]')
        axes[1].set_ylabel('draws')
        axes[1].legend(fontsize=8)
    for ax in axes:
        ax.grid(alpha=0.3)
    fig.suptitle(title or f'model error on piezo_link ({len(rows)} draws)', fontsize=10)


_DRAW = {SweepKind.GA_RESTARTS: _ga_restarts, SweepKind.DELAY_MAP: _delay_map,
         SweepKind.MODEL_ERROR: _model_error}


def write_sweep_png(kind: SweepKind, rows: Sequence[dict], path: Path,
                    title: str = '') -> Path:
    """Draw the rows of a `kind` sweep into `path` (parent must exist); returns the path."""
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(9, 4.2))
    try:
        _DRAW[kind](fig, rows, title)
        fig.tight_layout()
        fig.savefig(path, dpi=110)
    finally:
        plt.close(fig)
    return path
