"""Text of the [OptPZT] Table 3 study (:mod:`.optpzt_table3`): cases (a) and (b) side by side
with the paper's experiment, as printed by `flexarm cascade --only table3`."""
from __future__ import annotations

import math

from flexarm_studies.optpzt_table3 import (
    GAUGE_VOLTS_PER_MICROSTRAIN,
    OPTPZT_TABLE3,
    SETTLE_VOLTS,
    Table3Result,
    Table3Row,
)

#: the paper's Table 3 beside our rows: (residual, settling) text per (move, pzt)
PAPER_CELLS = {
    ('quintic', False): ('', f'{OPTPZT_TABLE3["quintic"]:.1f} s'),
    ('GA', False): ('', f'{OPTPZT_TABLE3["optimal"]:.1f} s'),
    ('GA', True): (f'{OPTPZT_TABLE3["residual_optimal+pzt_volts"]:.2f} V '
                   f'(<{100 * OPTPZT_TABLE3["residual_fraction_below"]:.0f} %)',
                   f'{OPTPZT_TABLE3["optimal+pzt"]:.1f} s'),
}


def _seconds(x: float) -> str:
    return 'never' if math.isinf(x) else f'{x:.2f} s'


def _cell(r: Table3Row) -> str:
    return (f'{r.residual_peak:6.2f} V {r.residual_percent:5.1f} %  {_seconds(r.settling):>7}'
            f'  {r.added:5.3f} s')


_SUB = f'{"residual":>8} {"% quint.":>7}  {"settle":>7}  {"added":>7}'


def table3_lines(res: Table3Result) -> list[str]:
    """The header lines and one line per move: case (a) | case (b) | [OptPZT]."""
    s, ga = res.settings, res.ga
    f1, z1 = res.design_mode
    fr, zr = res.modes[('b', False)]
    pa, pb = res.modes[('a', True)], res.modes[('b', True)]
    out = [
        f'[OptPZT] Table 3 / piezo_link: quintic 0 -> pi/2 rad in 0.5 s vs the GA move '
        f'(population {s.ga.population} x {s.ga.generations} generations, seed {s.ga.seed}, '
        f'on the optimiser\'s model: hub exact, PZT on; fitness '
        f'{ga.fitness / res.quintic_fitness:.3f} x quintic in {ga.seconds:.1f} s) vs '
        'ZV/ZVD/EI-shaped quintics',
        f'  residual = peak |gauge| after the move ({GAUGE_VOLTS_PER_MICROSTRAIN:g} V/µε root '
        f'strain), % of the quintic\'s; settle = after the move\'s end to {SETTLE_VOLTS:g} V; '
        'added = extra move time (shaper length)',
        f'  shapers on the model\'s first clamped mode {f1:.3f} Hz, zeta {z1:.4f} '
        f'(EI vtol {100 * s.vtol:g} %)',
        '  (a) the optimiser\'s model is the plant ([OptPZT] §4 simulation: hub follows the '
        'plan exactly)',
        f'  (b) rig: first clamped mode x {s.freq_scale:g} ({f1 * s.freq_scale:.3f} Hz), '
        f'damping x {s.damping_scale:g} (zeta {z1 * s.damping_scale:.4f}), hub in the PI '
        f'velocity loop at {s.bandwidth_hz:g} Hz (first mode as the loop sees it: '
        f'{fr:.3f} Hz, zeta {zr:.4f})',
        f'  with the PZT feedback the first mode is {pa[0]:.3f} Hz, zeta {pa[1]:.4f} in (a), '
        f'{pb[0]:.3f} Hz, zeta {pb[1]:.4f} in (b)',
    ]
    w = len(_cell(res.rows[0]))
    head = f'  {"move":26}| {"(a) model = plant":{w}} | {"(b) rig":{w}} | [OptPZT] Table 3 ' \
        '(experiment)'
    sub = f'  {"":26}| {_SUB:{w}} | {_SUB:{w}} | {"residual":16} settle'
    out += [head, sub]
    for ra in (r for r in res.rows if r.case == 'a'):
        rb = res.row('b', ra.move, ra.pzt)
        pres, pset = PAPER_CELLS.get((ra.move, ra.pzt), ('', ''))
        paper = f'{pres:16} {pset}'.rstrip() if (pres or pset) else '—'
        out.append(f'  {ra.label:26}| {_cell(ra)} | {_cell(rb)} | {paper}')
    return out
