"""The studies behind `bench/reproduce.py`, one function per paper, each returning a
:class:`~.reproduce_table.Section` measured in the call (no cached figure).

- [OptPZT] Table 3 (`optpzt_table3.run_table3`, the GA of the offline planner);
- [DelayKF] RMS ratio vs delay 0–6 ΔT and hybrid vs feedback only, for the disturbance as a
  hub torque, in the PZT channel and at the tip (`delaykf_disturbance`);
- [EAMPC] experiments 1–4 (the MPC in closed loop with the ideal inner loop,
  `planning.closed_loop`; the plane-1 disturbance through `vibration_study`);
- [Liang2024] through the hook below.

Hook for [Liang2024] (the collocation study lands separately): if the module
``flexarm_studies.liang2024_experiment`` exists and has ``run_comparison()``, it is called
with no argument and must return an iterable of rows, each a mapping with the keys
``figure``, ``paper`` (the paper's value as text), ``flexarm`` (flexarm's, measured in the
call, units included) and optionally ``note``. Absent module or function: every figure shows
"not implemented"; an exception: "failed" with its message.
"""
from __future__ import annotations

import importlib
import importlib.util
import math
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np

from flexarm_studies.reproduce_table import Row, Section, unmeasured

LIANG_MODULE = 'flexarm_studies.liang2024_experiment'
LIANG_FIGURES = (('max residual acceleration, optimised vs original', '−61.62 % (2.71 → 1.04)'),
                 ('residual vibration duration, optimised vs original',
                  '−70.89 % (1.58 → 0.46 s to < 0.3)'),
                 ('ZV input shaping: peak, time to < 0.3', '1.15 at 0.51 s (delayed), 0.69 s'))
OPTPZT_TITLE = 'Table 3 (piezo_link, 0 → π/2 rad in 0.5 s)'
DELAYKF_TITLE = 'RMS ratio of the tip acceleration (fem_link, lqr_hybrid / off)'
EAMPC_TITLE = 'Table 2 experiments 1–4 (tudora3, MPC K = 80, dt = 0.05 s)'
LIANG_TITLE = 'collocation vs original vs ZV (ind6 line)'

Progress = Callable[[str], None]


def _s(x: float) -> str:
    return 'never' if math.isinf(x) else f'{x:.2f} s'


def _within(value: float, paper: float, tol: float = 0.1) -> bool:
    """value within ±tol (relative) of the paper's: counted as reproduced."""
    return bool(math.isfinite(value) and abs(value - paper) <= tol * abs(paper))


def _said(ok: bool, text: str) -> str:
    return ('reproduced; ' if ok else 'not reproduced; ') + text


def optpzt(progress: Progress | None = None) -> Section:
    """[OptPZT] Table 3 on the optimiser's model (a) and on the rig (b)."""
    from flexarm_studies.optpzt_table3 import OPTPZT_TABLE3, Table3Settings, run_table3

    t0 = time.perf_counter()
    res = run_table3(Table3Settings())
    a = {(r.move, r.pzt): r for r in res.rows if r.case == 'a'}
    b = {(r.move, r.pzt): r for r in res.rows if r.case == 'b'}
    notes = {('quintic', False): ('(a) the optimiser\'s model, hub exact: close to the paper; '
                                  '(b) a rig (f₁ +5 %, damping ×1.5, hub in a 10 Hz PI loop): '
                                  'the loop damps the first mode (docs/offline_ga.md)'),
             ('GA', False): 'the GA move optimised with the PZT in the loop, run without it',
             ('GA', True): ('faster than the paper: its L-type gain is not given; here '
                            'k = −0.02 V·s/µε takes ζ₁ to ~0.06–0.08 (docs/offline_ga.md)')}
    rows = []
    for key, fig, paper in ((('quintic', False), 'settling to 0.1 V, quintic', 'quintic'),
                            (('GA', False), 'settling, GA-optimal move', 'optimal'),
                            (('GA', True), 'settling, GA-optimal move + PZT', 'optimal+pzt')):
        hit = [c for c, r in (('a', a[key]), ('b', b[key]))
               if _within(r.settling, OPTPZT_TABLE3[paper])]
        verdict = (f'reproduced (±10 %) on ({", ".join(hit)}); ' if hit
                   else 'not reproduced (±10 %); ')
        rows.append(Row(fig, f'{OPTPZT_TABLE3[paper]:.1f} s (experiment)',
                        f'(a) {_s(a[key].settling)}; (b) {_s(b[key].settling)}',
                        verdict + notes[key]))
    ga = a[('GA', True)], b[('GA', True)]
    limit = 100 * OPTPZT_TABLE3['residual_fraction_below']
    met = ['met' if g.residual_percent < limit else
           f'missed by {g.residual_percent - limit:.1f} points' for g in ga]
    rows.append(Row('residual peak, GA-optimal + PZT (% of the quintic)',
                    f'{OPTPZT_TABLE3["residual_optimal+pzt_volts"]:.2f} V (< {limit:.0f} %)',
                    f'(a) {ga[0].residual_peak:.2f} V ({ga[0].residual_percent:.1f} %); '
                    f'(b) {ga[1].residual_peak:.2f} V ({ga[1].residual_percent:.1f} %)',
                    f'"< {limit:.0f} %": (a) {met[0]}, (b) {met[1]}; volts differ with the '
                    'gauge amplifier (0.1 V/µε here, the paper\'s is not given)'))
    zv = a[('ZV', False)], b[('ZV', False)]
    rows.append(Row('ZV-shaped quintic (not in the paper): residual, settling',
                    '—', f'(a) {zv[0].residual_percent:.1f} %, {_s(zv[0].settling)}; '
                    f'(b) {zv[1].residual_percent:.1f} %, {_s(zv[1].settling)}, '
                    f'+{zv[0].added:.3f} s', 'a shaper adds time, the GA move does not'))
    return Section('[OptPZT]', OPTPZT_TITLE, tuple(rows), seconds=time.perf_counter() - t0)


def delaykf(progress: Progress | None = None) -> Section:
    """[DelayKF]: the disturbance-input study (`flexarm cascade --only fem-disturbance`)."""
    from flexarm_studies import delaykf_disturbance as dd

    t0 = time.perf_counter()
    s = dd.DisturbanceStudySettings()
    n = dd.n_runs(s)
    rows_ = dd.run_study(s, None if progress is None else
                         (lambda i, note: progress(f'[DelayKF] {i}/{n} {note}')))
    pct = lambda v: f'{100 * v:.1f} %'                   # noqa: E731
    out = []
    for v in dd.verdicts(rows_):
        where, dt = v.excitation_input, v.sample_time
        series = ' / '.join(f'{100 * dd.find(rows_, where, dt, "two_tone_noise", h, True):.1f}'
                            for h in s.delays)
        label = {'joint_torque': 'hub torque', 'pzt': 'PZT channel',
                 'tip_force': 'tip force'}[where]
        out.append(Row(f'{label}, ΔT = {1e3 * dt:g} ms: hybrid, delay 0…6 ΔT '
                       '(harmonic + noise)', '10 % → 4 % at 3 ΔT',
                       series + ' %', 'reproduced' if v.delay_reproduced else
                       _delay_note(where, dt)))
        out.append(Row(f'{label}, ΔT = {1e3 * dt:g} ms: feedback only → hybrid at 3 ΔT '
                       '(two-tone)', '10 % → 3.8 %',
                       f'{pct(v.feedforward_ratios[0])} → {pct(v.feedforward_ratios[1])} '
                       f'(true state and disturbance, 0 ΔT: {pct(v.oracle_feedforward[0])} → '
                       f'{pct(v.oracle_feedforward[1])})',
                       'reproduced' if v.feedforward_reproduced else _ff_note(where)))
    vs = dd.verdicts(rows_)
    hits = [f'{v.excitation_input} at {1e3 * v.sample_time:g} ms' for v in vs
            if v.delay_reproduced or v.feedforward_reproduced]
    out.append(Row('which disturbance input reproduces either claim (hub torque, PZT '
                   'channel, tip force; ΔT 2 and 5 ms)', '— (the paper: a torque)',
                   ', '.join(hits) if hits else 'none',
                   'criterion: both figures of a claim within ±50 % of the paper\'s '
                   '(docs/cascade.md#delaykf-where-the-disturbance-enters)'))
    return Section('[DelayKF]', DELAYKF_TITLE, tuple(out), seconds=time.perf_counter() - t0)


def _delay_note(where: str, dt: float) -> str:
    if where == 'pzt':
        return ('not reproduced: the 6-mode filter mis-estimates a disturbance in the PZT '
                'channel (docs/cascade.md)')
    if dt > 0.003:
        return ('not reproduced: the delay helps up to 3 ΔT at 5 ms (the weighting of the '
                'delay-free state), but from ~30 %, not 10 %')
    return 'not reproduced: Q0·I on the delay-free state makes every added delay worse at 2 ms'


def _ff_note(where: str) -> str:
    if where == 'pzt':
        return ('not reproduced with the estimate; with the true state and disturbance the '
                'matched feed-forward gives the paper\'s shape at 0 ΔT')
    return ('not reproduced: the disturbance\'s modal input lies almost outside the one '
            'PZT\'s (K_f = Γ̄⁺Γ_f cancels only the part along it)')


def eampc(progress: Progress | None = None, duration: float = 12.0) -> Section:
    """[EAMPC] experiments 1–4: conventional (β = 0) vs elasticity-aware (β = 1.5)."""
    from flexarm_nodes.models.registry import build_plant
    from flexarm_nodes.planning import closed_loop
    from flexarm_nodes.planning.mpc import MpcPlanner
    from flexarm_nodes.planning.reference import experiment, planner_chain
    from flexarm_nodes.planning.settings import MpcSettings
    from flexarm_studies import vibration_study as vs

    t0 = time.perf_counter()
    chain = planner_chain('tudora3')
    runs = {}
    for number in (1, 2, 3, 4):
        q0, goal = experiment(number)
        for beta in (0.0, 1.5):
            if progress is not None:
                progress(f'[EAMPC] experiment {number}, beta = {beta:g}')
            runs[(number, beta)] = closed_loop.run(
                MpcPlanner(MpcSettings(beta=beta), chain).setup(), q0, goal, duration)

    def f11(n: int, beta: float) -> np.ndarray:
        return np.abs(np.cos(runs[(n, beta)].q[:, 1]))
    rows = []
    dq = float(np.max(np.abs(runs[(1, 0.0)].q - runs[(1, 1.5)].q)))
    rows.append(Row('exp. 1 (q2 = 0): controllability f₁₁, aware vs conventional',
                    'at its maximum (1); both the same',
                    f'max f₁₁ {f11(1, 1.5).max():.3f} / {f11(1, 0.0).max():.3f}; '
                    f'max |Δq| {dq:.1e} rad',
                    _said(dq < 1e-3 and f11(1, 1.5).max() > 0.999, 'Fig. 3 (no number in '
                          'the text)')))
    rows.append(Row('exp. 2 (q2 = −π/4): peak f₁₁, aware (conventional)',
                    '"almost 1" (stays 0.7)',
                    f'{f11(2, 1.5).max():.3f} ({f11(2, 0.0).max():.3f})',
                    _said(f11(2, 1.5).max() > 0.9 and f11(2, 0.0).max() < 0.75, 'Fig. 3')))
    rows.append(Row('exp. 3 (q2 = −π/2): peak f₁₁, aware (conventional); q2 range',
                    'rises from 0 (stays 0); q2 leaves −π/2 and returns',
                    f'{f11(3, 1.5).max():.3f} ({f11(3, 0.0).max():.3f}); '
                    f'q2 {runs[(3, 1.5)].q[:, 1].min():.2f} … {runs[(3, 1.5)].q[:, 1].max():.2f}'
                    ' rad', _said(f11(3, 1.5).max() > 0.5 and f11(3, 0.0).max() < 0.05,
                                  'Fig. 3–4 (no number in the text)')))

    def half(n: int, beta: float) -> float:
        q2 = runs[(n, beta)].q[:, 1]
        return float(runs[(n, beta)].t[np.argmax(q2 < -np.pi / 4)])
    d = half(4, 1.5) - half(4, 0.0)
    rows.append(Row('exp. 4 (f₁₁ 1 → 0): joint 2 delayed; mean f₁₁ aware (conventional)',
                    'q2 moves later, f₁₁ kept higher longer',
                    f'q2 passes −π/4 {d:.2f} s later; mean f₁₁ {f11(4, 1.5).mean():.3f} '
                    f'({f11(4, 0.0).mean():.3f})',
                    _said(d > 0 and f11(4, 1.5).mean() > f11(4, 0.0).mean(),
                          'Fig. 6–7 (no number in the text)')))
    solve = np.concatenate([runs[(n, 1.5)].solve_times for n in (1, 2, 3, 4)])
    iters = np.concatenate([runs[(n, 1.5)].iterations for n in (1, 2, 3, 4)])
    rows.append(Row('planner solve time per step (aware, experiments 1–4)',
                    '19 ms average (IPOPT ≤ 25 iterations, i5-6500)',
                    f'mean {1e3 * np.mean(solve):.1f} ms, max {1e3 * np.max(solve):.1f} ms; '
                    f'mean {np.mean(iters):.1f} iterations',
                    'flexarm\'s real-time SQP (the default solver, not IPOPT) on a shared '
                    '2-core VM (docs/mpc.md); wall-clock, moves with the load'))
    plant = build_plant('tudora3')
    settle = {}
    for beta in (0.0, 1.5):
        if progress is not None:
            progress(f'[EAMPC] experiment 3 + plane-1 disturbance, beta = {beta:g}')
        q0, goal = experiment(3)
        settle[beta] = vs.disturbance_response(
            MpcPlanner(MpcSettings(beta=beta), chain).setup(), plant, q0, goal, 10.0,
            disturb_at=0.0)
    rows.append(Row('exp. 3, 50 µε plane-1 disturbance at t = 0: settling to 10 %, '
                    'conventional → aware', 'decays "noticeably faster" with aware planning',
                    f'{settle[0.0].settling_time:.2f} s → {settle[1.5].settling_time:.2f} s '
                    f'(RMS {settle[0.0].rms:.2f} → {settle[1.5].rms:.2f} µε)',
                    ('reproduced: faster with aware planning' if settle[1.5].settling_time
                     < settle[0.0].settling_time else 'not reproduced: not faster')
                    + ' — on the modal model with a fixed k₁₁ (vibration_study); the full '
                    'cascade in-process and `flexarm demo` over DDS agree in sign (the hit\'s '
                    'own decay, docs/aware_payoff.md)'))
    return Section('[EAMPC]', EAMPC_TITLE, tuple(rows), seconds=time.perf_counter() - t0)


def liang2024(progress: Progress | None = None) -> Section:
    """[Liang2024] through the hook of the module docstring."""
    t0 = time.perf_counter()
    if importlib.util.find_spec(LIANG_MODULE) is None:
        return unmeasured('[Liang2024]', LIANG_TITLE, LIANG_FIGURES, 'not implemented',
                          f'{LIANG_MODULE} is not there yet')
    try:
        mod = importlib.import_module(LIANG_MODULE)
        fn = getattr(mod, 'run_comparison', None)
        if fn is None:
            return unmeasured('[Liang2024]', LIANG_TITLE, LIANG_FIGURES, 'not implemented',
                              f'{LIANG_MODULE} has no run_comparison()')
        rows = tuple(_liang_row(r) for r in fn())
    except Exception as err:                     # a study's failure is a row, not a crash
        return unmeasured('[Liang2024]', LIANG_TITLE, LIANG_FIGURES, 'failed',
                          f'{type(err).__name__}: {err}')
    return Section('[Liang2024]', LIANG_TITLE, rows, seconds=time.perf_counter() - t0)


def _liang_row(r: Mapping) -> Row:
    missing = [k for k in ('figure', 'paper', 'flexarm') if k not in r]
    if missing:
        raise ValueError(f'run_comparison() row {dict(r)!r} lacks {", ".join(missing)}')
    return Row(str(r['figure']), str(r['paper']), str(r['flexarm']), str(r.get('note', '')))


@dataclass(frozen=True)
class Study:
    """A study of `bench/reproduce.py`: run(progress) -> Section; expected: its seconds on
    the shared 2-core machine (to skip it when the time limit would be passed); tag, title
    and the paper's figures for a section that is not measured."""

    run: Callable[[Progress | None], Section]
    expected: float
    tag: str
    title: str
    figures: tuple[tuple[str, str], ...]


def studies() -> tuple[Study, ...]:
    """Every paper's study, in the order of the table."""
    return (Study(optpzt, 10.0, '[OptPZT]', OPTPZT_TITLE,
                  (('settling to 0.1 V, quintic / GA / GA + PZT', '9.5 / 4.3 / 2.3 s'),
                   ('residual peak, GA-optimal + PZT', '0.72 V (< 10 %)'))),
            Study(delaykf, 100.0, '[DelayKF]', DELAYKF_TITLE,
                  (('hybrid, delay 0 → 3 ΔT', '10 % → 4 %'),
                   ('feedback only → hybrid', '10 % → 3.8 %'))),
            Study(eampc, 60.0, '[EAMPC]', EAMPC_TITLE,
                  (('experiments 1–4: controllability, joint-2 delay, plane-1 decay',
                    'Figs. 3–7'),)),
            Study(liang2024, 120.0 if importlib.util.find_spec(LIANG_MODULE) else 0.0,
                  '[Liang2024]', LIANG_TITLE, LIANG_FIGURES))
