"""The ind6 identification study as text: [Liang2024] Table 4 next to ours."""
from __future__ import annotations

import numpy as np

from flexarm_studies.ind6_identification import PAPER_R1, PAPER_R2, PAPER_REDUCTION, StudyResult

LABELS = {('ols', False): 'OLS, no friction (paper P2)', ('ols', True): 'OLS + eq. 3 friction',
          ('consistent', False): 'consistent, no friction',
          ('consistent', True): 'consistent + eq. 3 friction (paper P1)'}


def _row(label: str, values, fmt: str = '{:9.3f}', width: int = 42) -> str:
    return f'{label:<{width}s}' + ''.join(fmt.format(v) for v in values)


def study_lines(result: StudyResult) -> list[str]:
    """Lines of the study's tables (module docstring)."""
    n = len(result.joint_names)
    start, opt = result.excitation_condition
    lines = [f'excitation: cond(W_b) {start:.3g} (random start) -> {opt:.1f} (optimised)', '']
    head = _row('torque RMS on the validation run [N·m]',
                [f'j{j + 1}' for j in range(n)], '{:>9s}')
    for case in result.cases:
        lines += [f'== {case.name} ==', head]
        by = {(v.method, v.friction): v for v in case.variants}
        for key, label in LABELS.items():
            lines.append(_row(label, by[key].rms))
        p2, p1 = by[('ols', False)].rms, by[('consistent', True)].rms
        lines.append(_row('(P2 − P1) / P2 [%]', reduction(p2, p1), '{:9.1f}'))
        lines += [_row('[Liang2024] Table 4 R1 (P1)', PAPER_R1),
                  _row('[Liang2024] Table 4 R2 (P2)', PAPER_R2),
                  _row('[Liang2024] (R2 − R1) / R2 [%]', PAPER_REDUCTION, '{:9.1f}')]
        for key in (('ols', True), ('consistent', True)):
            v = by[key]
            lines.append(f'{LABELS[key]}: base parameters vs truth: median '
                         f'{100 * v.beta_error_median:.2f} %, max '
                         f'{100 * v.beta_error_max:.1f} %; friction coefficients, worst per '
                         'joint [%]: ' + ' '.join(f'{100 * e:.1f}' for e in v.friction_error))
        for key, label in LABELS.items():
            v = by[key]
            if v.ident.impossible:
                worst = ', '.join(f'{x.what} {x.value:.3g}' for x in v.ident.impossible)
                lines.append(f'{label}: physically impossible (least violating completion, '
                             f't* = {v.ident.worst:.3g}): {worst}')
            else:
                lines.append(f'{label}: physically consistent (t* = {v.ident.worst:.2g})')
        lines.append('')
    return lines


def reduction(p2: np.ndarray, p1: np.ndarray) -> np.ndarray:
    """(P2 − P1) / P2 per joint [%]."""
    return 100.0 * (np.asarray(p2) - np.asarray(p1)) / np.asarray(p2)
