"""PNG plots of a run for `flexarm report` (matplotlib, Agg backend).

Time axes: the run's time base (header stamps, `cli.bag_series`) from the run's first sample.
Value axes span at least a floor per quantity (:data:`AXIS_FLOORS`), so that a flat signal
shows as flat instead of autoscaling to numerical noise.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from flexarm_nodes.cli.bag_series import RunData
from flexarm_nodes.metrics.run_metrics import controllability
from flexarm_nodes.metrics.series import Series

#: Smallest value-axis span per plot (in the plot's unit).
AXIS_FLOORS = {'joint_angles': 0.02, 'velocity_reference': 0.02, 'strain': 2.0,
               'pzt_voltage': 2.0}


def run_start(run: RunData) -> float:
    """The first sample time of a run over its streams [s] (0 when it has none)."""
    starts = [float(s.t[0]) for s in (run.joints, run.strain, run.velocity_reference,
                                      run.pzt_voltage) if s is not None and len(s)]
    return min(starts, default=0.0)


def apply_floor(ax, floor: float) -> None:
    """Widen the value axis to at least `floor`, centred on the data."""
    lo, hi = ax.get_ylim()
    if hi - lo < floor:
        mid = 0.5 * (lo + hi)
        ax.set_ylim(mid - 0.5 * floor, mid + 0.5 * floor)


def _plot_series(ax, s: Series | None, cols, label_prefix: str, style: str = '-',
                 t0: float = 0.0) -> bool:
    if s is None or not len(s):
        return False
    for i in cols(s):
        ax.plot(s.t - t0, s.values[:, i], style, lw=0.9,
                label=f'{label_prefix}{s.names[i]}')
    return True


def _all(s):
    return range(len(s.names))


def _suffix(suffix):
    return lambda s: [i for i, n in enumerate(s.names) if n.endswith(suffix)]


def write_plots(runs: list[tuple[str, RunData]], out: Path) -> list[Path]:
    """Write joint angles, velocity references, strain, PZT voltage, controllability and
    strain spectrum PNGs into `out`; returns the paths written (one figure per quantity,
    every run overlaid)."""
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    from scipy.signal import welch

    out.mkdir(parents=True, exist_ok=True)
    specs = [
        ('joint_angles', 'joint angle [rad]', lambda r: r.joints, _suffix('.position')),
        ('velocity_reference', 'velocity reference [rad/s]', lambda r: r.velocity_reference,
         _all),
        ('strain', 'strain [µε]', lambda r: r.strain, _all),
        ('pzt_voltage', 'PZT voltage [V]', lambda r: r.pzt_voltage, _all),
    ]
    written = []
    styles = ['-', '--', ':']
    for fname, ylabel, get, cols in specs:
        fig, ax = plt.subplots(figsize=(8, 3.2))
        drawn = False
        for k, (label, run) in enumerate(runs):
            prefix = f'{label}: ' if len(runs) > 1 else ''
            drawn |= _plot_series(ax, get(run), cols, prefix, styles[k % 3], run_start(run))
        if drawn:
            apply_floor(ax, AXIS_FLOORS[fname])
            ax.set_xlabel(f'time [s] ({runs[0][1].time_base})')
            ax.set_ylabel(ylabel)
            ax.grid(alpha=0.3)
            ax.legend(fontsize=7, loc='best')
            fig.tight_layout()
            path = out / f'{fname}.png'
            fig.savefig(path, dpi=110)
            written.append(path)
        plt.close(fig)
    fig, ax = plt.subplots(figsize=(8, 3.2))
    drawn = False
    for k, (label, run) in enumerate(runs):
        if run.joints is not None and len(run.joints):
            t, f = controllability(run.joints)
            ax.plot(t - run_start(run), f, styles[k % 3], label=label)
            drawn = True
    if drawn:
        ax.set_xlabel('time [s]')
        ax.set_ylabel('controllability |cos q₂|')
        ax.set_ylim(-0.05, 1.05)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(out / 'controllability.png', dpi=110)
        written.append(out / 'controllability.png')
    plt.close(fig)
    fig, ax = plt.subplots(figsize=(8, 3.2))
    drawn = False
    for k, (label, run) in enumerate(runs):
        s = run.strain
        if s is None or len(s) < 64:
            continue
        fs = 1.0 / float(np.median(np.diff(s.t)))
        for i, name in enumerate(s.names):
            f, p = welch(s.values[:, i] - s.values[:, i].mean(), fs=fs,
                         nperseg=min(4096, len(s)))
            ax.semilogy(f, p, styles[k % 3], lw=0.9,
                        label=f'{label}: {name}' if len(runs) > 1 else name)
            drawn = True
    if drawn:
        ax.set_xlabel('frequency [Hz]')
        ax.set_ylabel('strain PSD [µε²/Hz]')
        ax.set_xlim(0, min(100.0, ax.get_xlim()[1]))
        ax.grid(alpha=0.3, which='both')
        ax.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(out / 'strain_spectrum.png', dpi=110)
        written.append(out / 'strain_spectrum.png')
    plt.close(fig)
    return written
