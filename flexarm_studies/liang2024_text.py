"""Text of the [Liang2024] experiment (flexarm_studies/liang2024_experiment.py) next to the
paper's Fig. 7 figures."""
from __future__ import annotations

import math

from flexarm_studies.liang2024_experiment import PAPER, LiangResult


def _pct(x: float, ref: float) -> str:
    if not (math.isfinite(x) and math.isfinite(ref)) or ref == 0:
        return '   n/a'
    return f'{100.0 * (x - ref) / ref:+6.1f} %'


def _s(x: float) -> str:
    return f'{x:6.3f} s' if math.isfinite(x) else '  > end'


def liang2024_lines(res: LiangResult) -> list[str]:
    s = res.settings
    o = res.rows[0]
    lines = [f'[Liang2024] / {s.robot}: flange line P1 (590, 0, 294) -> P2 (1317, 0, 294) mm '
             f'at {PAPER["speed"] * 1e3:g} mm/s, cosine ramps {s.ramp:g} s; residual '
             'vibration after the stop, world-vertical flange IMU specific force',
             f'  collocation N = {s.n_intervals}, path tolerance {s.path_tolerance * 1e3:g} mm:'
             f' IPOPT {res.collocation_status} after {res.collocation_iterations} iterations '
             f'({res.collocation_time:.2f} s); threshold {res.threshold:.3f} m/s² '
             f'(11.1 % of the original peak, at least 0.05); own frequency '
             f'{res.own_frequency:.2f} Hz (ζ {res.own_damping:.3f})',
             f'  {"move":<22} {"peak [m/s²]":>11} {"vs orig":>9} {"duration":>9} '
             f'{"vs orig":>9} {"added":>8} {"path dev":>9}']
    for r in res.rows:
        lines.append(f'  {r.name:<22} {r.peak:11.3f} {_pct(r.peak, o.peak):>9} '
                     f'{_s(r.settle):>9} {_pct(r.settle, o.settle):>9} '
                     f'{r.added_time:+7.3f}s {r.deviation * 1e3:7.2f}mm')
    lines.append(f'  [Liang2024] Fig. 7: original peak {PAPER["peak_original"]}, duration '
                 f'{PAPER["settle_original"]} s; optimised {PAPER["peak_optimised"]} '
                 f'({PAPER["peak_change"]:+.1f} %), {PAPER["settle_optimised"]} s '
                 f'({PAPER["duration_change"]:+.1f} %), path deviation '
                 f'{PAPER["deviation_mm"]} mm; ZV {PAPER["zv_frequency"]:g} Hz ζ '
                 f'{PAPER["zv_damping"]:g}: peak {PAPER["peak_zv"]}, {PAPER["settle_zv"]} s, '
                 f'delayed ≈ {PAPER["zv_delay"]} s')
    return lines
