"""The `flexarm sweep` PNG per kind (matplotlib, Agg backend), drawn from the result rows:

- ga_restarts: fitness / quintic fitness per restart (and the settling time, if run);
- delay_map: RMS ratio over (delay h, Q0) as a coloured grid, one panel per R;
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
    delays = sorted({r['delay'] for r in rows})
    q0s = sorted({r['q0'] for r in rows})
    rs = sorted({r['r'] for r in rows})
    cols = min(len(rs), 3)
    axes = fig.subplots((len(rs) + cols - 1) // cols, cols, squeeze=False).ravel()
    value = {(r['delay'], r['q0'], r['r']): r['rms_ratio'] for r in rows}
    top = max(1.0, max(value.values()))
    for ax, rr in zip(axes, rs):
        grid = np.array([[value[(h, q0, rr)] for h in delays] for q0 in q0s])
        im = ax.imshow(grid, origin='lower', aspect='auto', cmap='viridis_r', vmin=0.0,
                       vmax=top)
        if grid.size <= 100:
            for (i, j), v in np.ndenumerate(grid):
                ax.text(j, i, f'{100 * v:.0f}', ha='center', va='center', fontsize=7,
                        color='w' if v > 0.5 * top else 'k')
        ax.set_xticks(range(len(delays)), [str(h) for h in delays])
        ax.set_yticks(range(len(q0s)), [f'{q:.0e}' for q in q0s])
        ax.set_xlabel('input delay h [samples]')
        ax.set_ylabel('Q0')
        ax.set_title(f'R = {rr:g}', fontsize=9)
    for ax in axes[len(rs):]:
        ax.set_visible(False)
    fig.colorbar(im, ax=list(axes[:len(rs)]), label='RMS ratio of the tip acceleration '
                 '(controlled / off; cells in %)', shrink=0.9)
    fig.suptitle(title or 'delay × Q0 × R map on fem_link (hybrid law)', fontsize=10)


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

    n_r = len({r['r'] for r in rows}) if kind is SweepKind.DELAY_MAP else 1
    fig = plt.figure(figsize=(11, 4.2 * ((n_r + 2) // 3)) if n_r > 1 else (9, 4.2),
                     layout='constrained')
    try:
        _DRAW[kind](fig, rows, title)
        fig.savefig(path, dpi=110)
    finally:
        plt.close(fig)
    return path
