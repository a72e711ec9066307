"""Geometric vs model-based controllability metric in closed loop ([EAMPC] experiments 3, 4).

Planner (Table 1, β = 1.5) with the ideal-tracking-plus-lag inner loop, the tudora3 plant's
linearised elastic dynamics (2 lowest modes, re-linearised every 50 ms) and the paper's
fixed-gain strain feedback ξ_1 = k_11 δ_1 (tuned for 10 % added damping at q2 = 0). A
plane-1 disturbance of 50 µε hits at t = 0 (experiment 3, as the paper) or t = 2.5 s
(experiment 4, when the planners' q2 differ). Reported for conventional (β = 0), geometric
|cos q2| (eq. 20) and model-based metrics, from the disturbance's own response (run with the
hit − run without): its first-passage decay time T₁₀ to 10 % of the hit and decay rate σ
(metrics/decay.py, the figure `flexarm demo` prints), its settling to 10 % (5 µε) and RMS.

Experiment 3 also runs with Table 1's k_11 = 0.0022 in the ideal loop, and through the whole
cascade in one process (flexarm_studies/aware_payoff.py: the nonlinear plant, the velocity PI,
strain feedback with both Table 1 gains and their schedule, as the demo runs over DDS), so the
two loops report the same quantity side by side and the cause of any difference is measured:
inner loop, gains. Writes ``mpc_metric_exp3.png`` / ``mpc_metric_exp4.png`` to --out.

Usage: .venv/bin/python bench/mpc_metric_study.py [--out DIR]
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from flexarm_nodes.metrics.decay import isolated_decay
from flexarm_nodes.models.registry import build_plant
from flexarm_nodes.planning.model_metric import ModelMetric
from flexarm_nodes.planning.mpc import MpcPlanner
from flexarm_nodes.planning.reference import experiment, planner_chain
from flexarm_nodes.planning.settings import MpcSettings
from flexarm_studies import aware_payoff as ap
from flexarm_studies import vibration_study as vs

HIT = {3: 0.0, 4: 2.5}
HEAD = (f'{"exp":>3} {"loop, strain feedback":>34} {"planner":>12} {"T10 s":>6} '
        f'{"σ 1/s":>6} {"settle s":>8} {"rms µε":>7} {"q2 range rad":>16}')


def main(argv: list[str] | None = None) -> int:
    ap_ = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap_.add_argument('--out', default='docs/img')
    ap_.add_argument('--duration', type=float, default=10.0)
    args = ap_.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    plant = build_plant('tudora3')
    chain = planner_chain('tudora3')
    metric = ModelMetric.from_plant(plant, MpcSettings())
    print(f'model metric: pairs {metric.pairs}, trig-polynomial fit error {metric.fit_error:.4f}')
    variants = (('conventional', MpcSettings(beta=0.0), None),
                ('geometric', MpcSettings(), None),
                ('model', MpcSettings(metric='model'), metric.function()))
    planners = {name: MpcPlanner(settings, chain, c_C).setup()
                for name, settings, c_C in variants}
    print(HEAD)
    for number in (3, 4):
        q0, goal = experiment(number)
        window = 1.0 / float(plant.natural_frequencies(q0)[0])
        loops = [('ideal, k11 tuned 10 % (fixed)', None)]
        if number == 3:
            loops.append(('ideal, k11 Table 1 (fixed)', ap.TABLE1_GAINS[0]))
        for loop, k11 in loops:
            results = {}
            for name, planner in planners.items():
                kw = {} if k11 is None else {'k11': k11}
                r = vs.disturbance_response(planner, plant, q0, goal, args.duration,
                                            disturb_at=HIT[number], **kw)
                results[name] = r
                dec = isolated_decay(r.t_fast, r.strain[:, 0], HIT[number], 0.1, window)
                _line(number, loop, name, dec.decay_time_s, dec.decay_rate, r.settling_time,
                      r.rms, r.q[:, 1].min(), r.q[:, 1].max())
            if k11 is None:
                plot(number, results, out)
    full_cascade(args.duration + 3.0)
    return 0


def full_cascade(duration: float) -> None:
    """Experiment 3 through the whole cascade in-process (module docstring)."""
    plant = ap.tudora3_with_payload(0.3)
    q0, goal = experiment(3)
    hit0 = ap.plane1_hit(plant, q0)
    window = 1.0 / float(plant.natural_frequencies(q0)[0])
    names = {'ideal_k11': 'k11 tuned 10 % (fixed)', 'fixed': 'Table 1 (fixed)',
             'scheduled': 'Table 1 (scheduled)'}
    for gains, label in names.items():
        for planner in (ap.CONVENTIONAL, ap.Planner('geometric', 1.5),
                        ap.Planner('model', 1.5)):
            mpc = ap.build_planner(plant, plant.kinematics(), planner)
            hit = ap.run_move(plant, mpc, q0, goal, ap.GAINS[gains], duration, hit0)
            quiet = ap.run_move(plant, mpc, q0, goal, ap.GAINS[gains], duration)
            d = hit.strain[:, 0] - quiet.strain[:, 0]
            dec = isolated_decay(hit.t, d, 0.0, 0.1, window)
            above = np.flatnonzero(np.abs(d) >= 5.0)      # as VibrationRun.settling_time
            settle = float(hit.t[above[-1]]) if above.size else 0.0
            rms = float(np.sqrt(np.mean(d ** 2)))
            name = 'conventional' if planner.beta == 0 else planner.metric
            _line(3, f'cascade, {label}', name, dec.decay_time_s,
                  dec.decay_rate, settle, rms, hit.q[:, 1].min(), hit.q[:, 1].max())


def _line(number, loop, name, t10, sigma, settle, rms, q2_lo, q2_hi) -> None:
    print(f'{number:>3} {loop:>34} {name:>12} {t10:>6.2f} {sigma:>6.2f} {settle:>8.2f} '
          f'{rms:>7.2f} [{q2_lo:6.2f}, {q2_hi:6.2f}]', flush=True)


def plot(number: int, results: dict, out: Path) -> None:
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    fig, (ax_s, ax_q) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    for (name, r), color in zip(results.items(), ('0.5', 'k', 'tab:red')):
        ax_s.plot(r.t_fast, r.strain[:, 0], color=color, lw=0.9,
                  label=f'{name} (settles {r.settling_time:.2f} s)')
        ax_q.plot(r.t, r.q[:, 1], color=color, label=name)
    ax_s.set_ylabel('plane-1 disturbance response δ1 [µε]')
    ax_s.set_title(f'experiment {number}: plane-1 disturbance at t = {HIT[number]:g} s')
    ax_s.legend(fontsize=8)
    ax_s.grid(True, alpha=0.3)
    ax_q.set_ylabel('q2 [rad]')
    ax_q.set_xlabel('t [s]')
    ax_q.grid(True, alpha=0.3)
    ax_q.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / f'mpc_metric_exp{number}.png', dpi=110)
    plt.close(fig)


if __name__ == '__main__':
    sys.exit(main())
