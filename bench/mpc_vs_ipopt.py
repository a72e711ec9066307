"""[EAMPC] MPC: paper-faithful IPOPT vs flexarm's planner, closed loop, same run.

Both solve the same NLP (Table 1 settings, β = 1.5, exact L1 terminal):
- ``ipopt``: the paper's setup — IPOPT, tol 1e-3, ≤ 25 iterations, MUMPS (MA27 is not in the
  casadi wheel), variables x_0..x_K, u_0..u_{K−1} (plain layout), warm-started primal.
- ``flexarm``: flexarm's default planner, the real-time SQP (``solver='sqp'``): the dynamics
  substituted exactly (u_k = (x_{k+1} − x_k)/Δt), one convex QP per sample solved by a compiled
  banded interior point (Mehrotra), warm-started from the shifted plan and multipliers.
- ``fatrop``: the previous default, for reference: fatrop (structure-exploiting interior
  point, Riccati recursion over the 80 stages) on the NLP, stage layout, warm start.

For each Table 2 experiment both closed loops (ideal inner loop q ← q + Δt u_0) run
interleaved step by step, so machine load hits both alike. Prints per method and experiment
the median / p95 solve time and the closed-loop cost Σ[uᵀRu + c(q)], then the summary line
``ratio_vs_ipopt=<median ratio> max_cost_delta_pct=<worst of four>``.

Usage: .venv/bin/python bench/mpc_vs_ipopt.py [--duration S] [--experiments 1 2 3 4]
"""
from __future__ import annotations

import argparse
import sys

import numpy as np

from flexarm_nodes.planning.mpc import MpcPlanner
from flexarm_nodes.planning.reference import experiment, planner_chain
from flexarm_nodes.planning.settings import MpcSettings

METHODS = ('ipopt', 'fatrop', 'flexarm')


def make(method: str, chain) -> MpcPlanner:
    solver = {'ipopt': 'ipopt', 'fatrop': 'fatrop', 'flexarm': 'sqp'}[method]
    return MpcPlanner(MpcSettings(solver=solver), chain).setup()


def run_pair(number: int, duration: float, chain) -> dict:
    q0, goal = experiment(number)
    planners = {m: make(m, chain) for m in METHODS}
    state = {m: q0.copy() for m in METHODS}
    times = {m: [] for m in METHODS}
    cost = dict.fromkeys(METHODS, 0.0)
    fails = dict.fromkeys(METHODS, 0)
    for p in planners.values():
        p.set_goal(goal)
    steps = int(round(duration / MpcSettings().dt))
    for _ in range(steps):
        for m in METHODS:
            p, q = planners[m], state[m]
            res = p.step(q)
            times[m].append(res.solve_time)
            fails[m] += int(res.safe)
            cost[m] += p.stage_cost(q, res.u0)
            state[m] = q + p.settings.dt * res.u0
    return {'times': {m: np.array(v) for m, v in times.items()}, 'cost': cost, 'fails': fails,
            'final': state}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--duration', type=float, default=10.0, help='closed-loop time [s]')
    ap.add_argument('--experiments', type=int, nargs='+', default=[1, 2, 3, 4])
    ap.add_argument('--robot', default='tudora3')
    args = ap.parse_args(argv)
    chain = planner_chain(args.robot)
    ratios, deltas = [], []
    all_times = {m: [] for m in METHODS}
    print(f'{"exp":>3} {"method":>8} {"median ms":>10} {"p95 ms":>8} {"cost":>10} {"fails":>5}')
    for number in args.experiments:
        out = run_pair(number, args.duration, chain)
        for m in METHODS:
            t = out['times'][m] * 1e3
            all_times[m].append(t)
            print(f'{number:>3} {m:>8} {np.median(t):>10.3f} {np.percentile(t, 95):>8.3f} '
                  f'{out["cost"][m]:>10.3f} {out["fails"][m]:>5}')
        ratios.append(np.median(out['times']['ipopt']) / np.median(out['times']['flexarm']))
        ref = out['cost']['ipopt']
        deltas.append(100.0 * abs(out['cost']['flexarm'] - ref) / ref)
        r_f = np.median(out['times']['ipopt']) / np.median(out['times']['fatrop'])
        d_f = 100.0 * abs(out['cost']['fatrop'] - ref) / ref
        print(f'{number:>3} ratio {ratios[-1]:.2f}  cost delta {deltas[-1]:.3f} %   '
              f'(fatrop: ratio {r_f:.2f}, cost delta {d_f:.3f} %)')
    for m in METHODS:
        t = np.concatenate(all_times[m])
        print(f'all {m:>8} median {np.median(t):.3f} ms  p95 {np.percentile(t, 95):.3f} ms')
    t_i, t_f = (np.concatenate(all_times[m]) for m in ('ipopt', 'flexarm'))
    t_fa = np.concatenate(all_times['fatrop'])
    print(f'fatrop ratio_vs_ipopt={np.median(t_i) / np.median(t_fa):.2f}')
    print(f'ratio_vs_ipopt={np.median(t_i) / np.median(t_f):.2f} '
          f'max_cost_delta_pct={max(deltas):.3f}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
