"""Plots of [EAMPC] experiments 3 and 4: q(t) and f11 = |cos q2|(t), conventional vs aware.

Closed loop with the ideal inner loop (q ← q + Δt u_0), Table 1 settings; β = 0 (dashed) vs
β = 1.5 (solid), as the paper's Figs. 3, 4, 6 and 7. Writes ``mpc_exp3.png`` and
``mpc_exp4.png`` into --out (default docs/img) and prints the figures of merit.

Usage: .venv/bin/python bench/mpc_plots.py [--out DIR] [--duration S]
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from flexarm_nodes.planning import closed_loop
from flexarm_nodes.planning.mpc import MpcPlanner
from flexarm_nodes.planning.reference import experiment, planner_chain
from flexarm_nodes.planning.settings import MpcSettings


def runs(number: int, duration: float, chain) -> dict:
    q0, goal = experiment(number)
    return {beta: closed_loop.run(MpcPlanner(MpcSettings(beta=beta), chain).setup(), q0, goal,
                                  duration) for beta in (0.0, 1.5)}


def plot(number: int, result: dict, out: Path) -> Path:
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    fig, (ax_q, ax_f) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    colors = ('tab:blue', 'tab:orange', 'tab:green')
    for beta, style in ((1.5, '-'), (0.0, '--')):
        run = result[beta]
        label = 'elasticity-aware (β = 1.5)' if beta else 'conventional (β = 0)'
        for j in range(3):
            ax_q.plot(run.t, run.q[:, j], style, color=colors[j],
                      label=f'q{j + 1} {label}' if j == 0 or beta else f'q{j + 1}')
        ax_f.plot(run.t, np.abs(np.cos(run.q[:, 1])), style, color='k', label=label)
    ax_q.set_ylabel('q [rad]')
    ax_q.set_title(f'[EAMPC] experiment {number}: joint angles (solid aware, dashed '
                   'conventional)')
    ax_q.grid(True, alpha=0.3)
    ax_q.legend(fontsize=7, ncol=2)
    ax_f.set_ylabel('f11 = |cos q2|')
    ax_f.set_xlabel('t [s]')
    ax_f.set_ylim(-0.05, 1.05)
    ax_f.grid(True, alpha=0.3)
    ax_f.legend(fontsize=8)
    fig.tight_layout()
    path = out / f'mpc_exp{number}.png'
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--out', default='docs/img', help='output directory')
    ap.add_argument('--duration', type=float, default=12.0, help='closed-loop time [s]')
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    chain = planner_chain('tudora3')
    for number in (3, 4):
        result = runs(number, args.duration, chain)
        path = plot(number, result, out)
        aware, conv = result[1.5], result[0.0]
        f_aware = np.abs(np.cos(aware.q[:, 1]))
        f_conv = np.abs(np.cos(conv.q[:, 1]))
        print(f'exp {number}: max f11 aware {f_aware.max():.3f} conventional {f_conv.max():.3f}; '
              f'mean f11 aware {f_aware.mean():.3f} conventional {f_conv.mean():.3f}; '
              f'reached aware {aware.reached_at:.2f} s conventional {conv.reached_at:.2f} s '
              f'-> {path}')
        if number == 4:
            def half(run):
                return run.t[np.argmax(run.q[:, 1] < -np.pi / 4)]
            print(f'exp 4: q2 passes -pi/4 at {half(aware):.2f} s (aware) vs '
                  f'{half(conv):.2f} s (conventional): delay {half(aware) - half(conv):.2f} s')
    return 0


if __name__ == '__main__':
    sys.exit(main())
