"""PNG of the [Liang2024] experiment: the vertical flange residual of each move around the
stop, like the paper's Fig. 7 (matplotlib, Agg backend)."""
from __future__ import annotations

from pathlib import Path

from flexarm_studies.liang2024_experiment import LiangResult


def write_liang2024_png(res: LiangResult, path: str | Path, before: float = 0.6) -> Path:
    """Plot each trace from `before` s ahead of the original's stop to the end."""
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    path = Path(path)
    fig, ax = plt.subplots(figsize=(9, 4.5))
    for tr in res.traces:
        m = tr.t >= res.stop_time - before
        ax.plot(tr.t[m] - res.stop_time, tr.accel[m], lw=1.0, label=tr.name)
    for y in (res.threshold, -res.threshold):
        ax.axhline(y, color='k', lw=0.6, ls=':')
    ax.axvline(0.0, color='k', lw=0.6)
    s = res.settings
    ax.set_xlabel('time after the original\'s stop [s]')
    ax.set_ylabel('vertical flange specific force − rest [m/s²]')
    ax.set_title(f'[Liang2024] line on {s.robot}: ramps {s.ramp:g} s, collocation N = '
                 f'{s.n_intervals} ({res.collocation_status}); dotted: threshold')
    ax.legend(loc='upper right', fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
