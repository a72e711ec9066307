"""Geometric vs model-based controllability metric in closed loop ([EAMPC] experiments 3, 4).

Planner (Table 1, β = 1.5) with the ideal-tracking-plus-lag inner loop, the tudora3 plant's
linearised elastic dynamics (2 lowest modes, re-linearised every 50 ms) and the paper's
fixed-gain strain feedback ξ_1 = k_11 δ_1 (tuned for 10 % added damping at q2 = 0). A
plane-1 disturbance of 50 µε hits at t = 0 (experiment 3, as the paper) or t = 2.5 s
(experiment 4, when the planners' q2 differ). Reported: settling time of the disturbance's own
response to 10 % (5 µε) and its RMS, for conventional (β = 0), geometric |cos q2| (eq. 20)
and model-based metrics. Writes ``mpc_metric_exp3.png`` / ``mpc_metric_exp4.png`` to --out.

Usage: .venv/bin/python bench/mpc_metric_study.py [--out DIR]
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from flexarm_nodes.models.registry import build_plant
from flexarm_nodes.planning.model_metric import ModelMetric
from flexarm_nodes.planning.mpc import MpcPlanner
from flexarm_nodes.planning.reference import experiment, planner_chain
from flexarm_nodes.planning.settings import MpcSettings
from flexarm_studies import vibration_study as vs

HIT = {3: 0.0, 4: 2.5}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--out', default='docs/img')
    ap.add_argument('--duration', type=float, default=10.0)
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    plant = build_plant('tudora3')
    chain = planner_chain('tudora3')
    metric = ModelMetric.from_plant(plant, MpcSettings())
    print(f'model metric: pairs {metric.pairs}, trig-polynomial fit error {metric.fit_error:.4f}')
    variants = (('conventional', MpcSettings(beta=0.0), None),
                ('geometric', MpcSettings(), None),
                ('model', MpcSettings(metric='model'), metric.function()))
    print(f'{"exp":>3} {"planner":>12} {"settle s":>9} {"rms µε":>8} {"q2 range rad":>16}')
    for number in (3, 4):
        q0, goal = experiment(number)
        results = {}
        for name, settings, c_C in variants:
            planner = MpcPlanner(settings, chain, c_C).setup()
            r = vs.disturbance_response(planner, plant, q0, goal, args.duration,
                                        disturb_at=HIT[number])
            results[name] = r
            print(f'{number:>3} {name:>12} {r.settling_time:>9.2f} {r.rms:>8.2f} '
                  f'[{r.q[:, 1].min():6.2f}, {r.q[:, 1].max():6.2f}]')
        plot(number, results, out)
    return 0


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
