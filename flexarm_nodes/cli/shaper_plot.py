"""The `flexarm calibrate-shaper` PNG (matplotlib, Agg backend), in the spirit of Klipper's
calibration graph: remaining vibration [% of unshaped] against frequency, one curve per
shaper, the ±robust band shaded and the target level dashed."""
from __future__ import annotations

from pathlib import Path

from flexarm_nodes.offline.shaper_calibration import Calibration


def write_calibration_png(cal: Calibration, path: Path, title: str = '') -> Path:
    """Draw `cal` into `path` (parent must exist); returns the path."""
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    f0 = cal.modes[0].frequency_hz
    fig, ax = plt.subplots(figsize=(8, 4.2))
    ax.axvspan(f0 * (1 - cal.robust_band), f0 * (1 + cal.robust_band), color='0.92',
               label=f'±{cal.robust_band * 100:g} % frequency error')
    ax.axhline(cal.target, color='0.4', ls='--', lw=0.8, label=f'target {cal.target:g} %')
    for s in cal.scores:
        mark = ' (recommended)' if s.name == cal.recommended else ''
        ax.plot(f0 * (1 + s.errors), s.remaining, lw=2.2 if mark else 1.3,
                label=f'{s.name}: +{s.added_s * 1000:.0f} ms, worst ±{cal.robust_band * 100:g}'
                      f' % {s.worst_robust:.1f} %{mark}')
    ax.set_xlabel(f'true frequency of the first mode [Hz] (designed at {f0:.3f} Hz; other '
                  'modes scaled alike)' if len(cal.modes) > 1 else
                  f'true frequency [Hz] (designed at {f0:.3f} Hz)')
    ax.set_ylabel('remaining vibration [% of unshaped]')
    ax.set_ylim(0, max(25.0, 1.05 * min(100.0, max(s.remaining.max() for s in cal.scores))))
    ax.set_xlim(f0 * (1 - cal.band), f0 * (1 + cal.band))
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc='upper center')
    modes = ', '.join(f'{m.frequency_hz:.3f} Hz ζ={m.damping_ratio:.3f}' for m in cal.modes)
    ax.set_title(title or f'input shapers at {modes}', fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
