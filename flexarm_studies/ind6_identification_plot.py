"""The ind6 identification study as a PNG (matplotlib, Agg): measured against predicted
torque on the validation run, per joint, for the paper's P2 (OLS, no friction) and P1
(physically consistent + eq. 3 friction) — the analogue of [Liang2024] Figs. 1 and 2."""
from __future__ import annotations

from pathlib import Path

from flexarm_studies.ind6_identification import StudyResult


def write_study_png(result: StudyResult, path: str | Path, case: int = -1) -> Path:
    """Draw case `case` (default the noisy + mismatch one) of `result` into `path`."""
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    c = result.cases[case]
    by = {(v.method, v.friction): v for v in c.variants}
    p2, p1 = by[('ols', False)], by[('consistent', True)]
    n = len(result.joint_names)
    fig, axes = plt.subplots(n, 1, figsize=(9, 1.7 * n), sharex=True)
    for j, ax in enumerate(axes):
        ax.plot(c.validation_t, c.validation_tau[:, j], color='k', lw=1.4, label='measured')
        ax.plot(c.validation_t, p2.predicted[:, j], color='tab:red', lw=1.0,
                label=f'OLS, no friction (RMS {p2.rms[j]:.2f})')
        ax.plot(c.validation_t, p1.predicted[:, j], color='tab:blue', lw=1.0, ls='--',
                label=f'consistent + friction (RMS {p1.rms[j]:.2f})')
        ax.set_ylabel(f'{result.joint_names[j]}\n[N·m]')
        ax.legend(loc='upper right', fontsize=7, ncol=3)
    axes[-1].set_xlabel('time on the validation run [s]')
    fig.suptitle(f'ind6 identification, {c.name}: torque on the validation trajectory')
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=80)
    plt.close(fig)
    return path
