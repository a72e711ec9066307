"""Goal-run figures of a recorded [EAMPC] run and the aware-vs-conventional comparison.

From a bag decoded by `cli/bag_series.load_run` (times = header stamps, sim time):
- time to reach T_r = t(first mpc_planner status with state `reached` for the goal) −
  t(the goal's `accepted` event) [s];
- f11 peak: max of the planner's f_11 = |z_1ᵀn_1| ([EAMPC] eq. 9) over the run;
- plane-1 strain δ_1 (gauge `gauge`, µε) relative to its static offset δ̄_1 (mean of the
  last 10 %, `metrics.run_metrics.static_offset`): settling time to `threshold` measured from
  the first sample, t = 0, when the initial plane-1 disturbance acts
  (`metrics.run_metrics.settling_time`; [EAMPC] Fig. 5 compares the decay of the plane-1
  disturbance) and RMS √mean((δ_1 − δ̄_1)²) over the record; the comparison gives
  RMS_aware / RMS_conventional. The goal is accepted when the planner is up (`goal_at_s`
  after t = 0, a few planner ticks; it depends on the machine's load).
The strain includes what the motion itself induces (a yaw acceleration loads plane 1 when
f_11 > 0), not only the disturbance's own response.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from flexarm_nodes.metrics.run_metrics import rms_after, settling_time, static_offset


@dataclass(frozen=True)
class GoalRunFigures:
    time_to_reach_s: float | None   # None: never reached in the record
    goal_at_s: float | None         # goal accepted, after the first sample
    f11_peak: float
    q2_range: tuple[float, float]
    settling_s: float | None        # None: not settled at the end of the record
    rms: float
    peak: float
    sim_s: float


def _planner_entries(status):
    for t, entries in status:
        for e in entries:
            if e.name == 'mpc_planner':
                yield t, e.values


def goal_run_figures(run, gauge: str = 'gauge1', threshold: float = 5.0) -> GoalRunFigures:
    """Figures of one run (module docstring). `run` is a cli.bag_series.RunData."""
    t_acc = t_reach = None
    f11 = []
    for t, v in _planner_entries(run.status):
        # the acceptance event, or (a recorder that subscribed to status after it) the first
        # periodic entry that carries a goal id
        if t_acc is None and (v.get('event') == 'accepted' or
                              ('event' not in v and v.get('goal_id'))):
            t_acc = t
        if 'f11' in v:
            try:
                f11.append(float(v['f11']))
            except ValueError:
                pass
        if v.get('state') == 'reached' and t_reach is None and t_acc is not None:
            t_reach = t
    if run.strain is None or gauge not in run.strain.names:
        raise ValueError(f'the bag has no strain channel {gauge!r}')
    t = run.strain.t
    x = run.strain.values[:, list(run.strain.names).index(gauge)]
    t0 = float(t[0])
    off = static_offset(x)
    q2 = (math.nan, math.nan)
    if run.joints is not None and 'joint2.position' in run.joints.names:
        col = run.joints.values[:, list(run.joints.names).index('joint2.position')]
        q2 = (float(col.min()), float(col.max()))
    after = x[t >= t0]
    return GoalRunFigures(
        time_to_reach_s=None if t_reach is None else t_reach - t_acc,
        goal_at_s=None if t_acc is None else t_acc - t0,
        f11_peak=max(f11) if f11 else math.nan, q2_range=q2,
        settling_s=settling_time(t, x, threshold, t0, off), rms=rms_after(t, x, t0, off),
        peak=float(np.max(np.abs(after - off))) if after.size else 0.0,
        sim_s=float(t[-1] - t[0]))


def _num(x: float | None, unit: str = 's', digits: int = 2) -> str:
    return 'never' if x is None else f'{x:.{digits}f} {unit}'.rstrip()


def comparison_lines(conv: GoalRunFigures, aware: GoalRunFigures, threshold: float,
                     gauge: str = 'gauge1') -> list[str]:
    """The demo's table: conventional vs elasticity-aware, and the aware/conventional ratios."""
    rows = [('goal accepted at', _num(conv.goal_at_s), _num(aware.goal_at_s)),
            ('time to reach', _num(conv.time_to_reach_s), _num(aware.time_to_reach_s)),
            ('f11 peak', f'{conv.f11_peak:.3f}', f'{aware.f11_peak:.3f}'),
            ('q2 range [rad]', f'{conv.q2_range[0]:.3f} .. {conv.q2_range[1]:.3f}',
             f'{aware.q2_range[0]:.3f} .. {aware.q2_range[1]:.3f}'),
            (f'{gauge} settling to {threshold:g} µε', _num(conv.settling_s),
             _num(aware.settling_s)),
            (f'{gauge} peak |δ − δ̄|', f'{conv.peak:.1f} µε', f'{aware.peak:.1f} µε'),
            (f'{gauge} RMS', f'{conv.rms:.2f} µε', f'{aware.rms:.2f} µε')]
    lines = [f'  {"":28s} {"conventional (β=0)":>20s} {"aware (β=1.5)":>20s}']
    lines += [f'  {a:28s} {b:>20s} {c:>20s}' for a, b, c in rows]
    lines.append(_ratio_line(conv, aware, f'{gauge} RMS'))
    return lines


def _ratio_line(conv, aware, what: str) -> str:
    """'aware / conventional: <what> ratio r, settling-time ratio s' (n/a where undefined)."""
    ratio = aware.rms / conv.rms if conv.rms > 0 else math.nan
    ts = (f'{aware.settling_s / conv.settling_s:.2f}'
          if aware.settling_s is not None and conv.settling_s else 'n/a')
    return f'  aware / conventional: {what} ratio {ratio:.2f}, settling-time ratio {ts}'


@dataclass(frozen=True)
class ResponseFigures:
    """The disturbance's own plane-1 response d(t) = δ_hit(t) − δ_quiet(t − Δ)."""

    settling_s: float | None
    rms: float
    peak: float


def _accepted_at(run) -> float:
    for t, v in _planner_entries(run.status):
        if v.get('event') == 'accepted' or ('event' not in v and v.get('goal_id')):
            return t
    return float(run.strain.t[0])


def accepted_after_start(run) -> float:
    """Time from the run's first strain sample (the hit) to the goal's acceptance [s]."""
    return _accepted_at(run) - float(run.strain.t[0])


def disturbance_response(hit, quiet, gauge: str = 'gauge1', from_hit: bool = False
                         ) -> tuple[np.ndarray, np.ndarray]:
    """(t, d) with d(t) = δ_hit(t) − δ_quiet(t − Δ), Δ = t_acc,hit − t_acc,quiet: the same
    scenario run with and without the initial disturbance, aligned on the goal's acceptance
    so that both motions coincide (the mpc study's 'run with the hit minus the run without
    it', docs/mpc.md); t from the first sample where both runs are recorded. `from_hit`: t
    from the hit run's first sample, where the hit acts, taking the quiet run before its own
    first aligned sample at that sample's value (it is at rest until its goal is accepted;
    without this a quiet run whose goal came Δ > 0 earlier cuts the hit's first Δ seconds,
    where its peak is)."""
    shift = _accepted_at(hit) - _accepted_at(quiet)
    th = hit.strain.t
    xh = hit.strain.values[:, list(hit.strain.names).index(gauge)]
    tq = quiet.strain.t + shift
    xq = quiet.strain.values[:, list(quiet.strain.names).index(gauge)]
    keep = th <= tq[-1]
    if not from_hit:
        keep &= th >= tq[0]
    return th[keep], xh[keep] - np.interp(th[keep], tq, xq)


def response_figures(t: np.ndarray, d: np.ndarray, threshold: float) -> ResponseFigures:
    """Settling of |d| to `threshold` from t[0] (offset 0), RMS and peak of d."""
    if d.size == 0:
        return ResponseFigures(None, math.nan, math.nan)
    return ResponseFigures(settling_time(t, d, threshold, float(t[0]), 0.0),
                           rms_after(t, d, float(t[0]), 0.0), float(np.max(np.abs(d))))


def isolated_plane1_decay(hit, quiet, window: float, gauge: str = 'gauge1',
                          fraction: float = 0.1):
    """First-passage decay (metrics/decay.py) of the disturbance's own response
    d = δ_hit − δ_quiet (:func:`disturbance_response`, `from_hit`), from the hit at the hit
    run's first sample:
    how fast the plane-1 hit dies out, the quantity [EAMPC] Fig. 5 compares and
    bench/mpc_metric_study.py reports for the ideal inner loop."""
    from flexarm_nodes.metrics.decay import isolated_decay

    t, d = disturbance_response(hit, quiet, gauge, from_hit=True)
    if t.size < 2:
        raise ValueError('the hit and quiet runs do not overlap in time')
    return isolated_decay(t, d, float(t[0]), fraction, window)


def decay_lines(decays: dict, labels: dict, reference: str = 'conventional') -> list[str]:
    """The demo's last table: T_f and σ of each run's isolated response, and each aware run's
    decay-time ratio to `reference`. `decays` maps run → IsolatedDecay, `labels` run → column
    heading (same keys, in column order)."""
    keys = list(labels)
    frac = next(iter(decays.values())).fraction
    lines = [f'  isolated plane-1 decay (hit run − quiet run; first passage to '
             f'{100 * frac:g} % of the hit):',
             f'  {"":28s}' + ''.join(f' {labels[k]:>22s}' for k in keys)]
    rows = [('hit peak a0', [f'{decays[k].peak:.1f} µε' for k in keys]),
            (f'decay time T{100 * frac:g}', [_num(None if math.isinf(decays[k].decay_time_s)
                                                 else decays[k].decay_time_s) for k in keys]),
            ('decay rate σ', [f'{decays[k].decay_rate:.2f} 1/s' for k in keys])]
    lines += [f'  {a:28s}' + ''.join(f' {c:>22s}' for c in cells) for a, cells in rows]
    ref, ref_rate = decays[reference].decay_time_s, decays[reference].decay_rate
    for k in keys:
        if k == reference:
            continue
        r = decays[k].decay_time_s / ref if math.isfinite(ref) and ref > 0 else math.nan
        rr = decays[k].decay_rate / ref_rate if ref_rate > 0 else math.nan
        lines.append(f'  {labels[k]} / conventional: plane-1 decay-time ratio {r:.2f}, '
                     f'decay-rate ratio {rr:.2f}')
    lines.append('  (decay-time ratio < 1 and decay-rate ratio > 1: the hit dies out faster '
                 'with the aware planner; T is resolved to half a period of the mode)')
    return lines
