"""The [OptPZT] GA-optimised point-to-point move on piezo_link: GA time, fitness against the
plain quintic, the batch speed-up, and a gradient-based optimiser on the same objective.

    .venv/bin/python bench/ga.py [--repeats N] [--no-pzt] [--seed S] [--png PATH]

Problem (flexarm_nodes/offline, docs/offline_ga.md): 0 → π/2 rad in 0.5 s, 10 knot
deviations within ±0.1 rad, fitness w_move ∫E_v (move) + w_residual ∫E_v (after, until
settled), |θ̈| ≤ 80 rad/s² by penalty, |V| ≤ 150 V by saturation; the velocity loop (PI
10 Hz) and, unless --no-pzt, the L-type PZT feedback in the loop. GA: population 50 ×
60 generations (DEAP operators, each generation one batch simulation), a progress bar on
stderr.

Figures (medians of --repeats, same seed, so every repeat finds the same move):
- ga_seconds: wall time of the whole GA run; the part spent in DEAP's operators is printed
  (the most an own GA implementation could save);
- batch_speedup: fitness of 50 individuals in one vectorised batch against the same 50
  simulated one at a time (the same code with a population of one), measured here;
- gradient: scipy L-BFGS-B from the quintic, forward-difference gradients as batches;
- settling of the root strain to 1 µε (the paper's 0.1 V) for the quintic and the
  optimised move, with and without the PZT feedback (cf. [OptPZT] Table 3).
Writes the convergence history (best and mean per generation) to docs/img/ga_convergence.png.
Last line: `ga_seconds=<t> best_fitness=<f> quintic_fitness=<q> batch_speedup=<x>`.
"""
from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import numpy as np

from flexarm_nodes.cli.progress_bar import ProgressBar
from flexarm_nodes.models.registry import build_plant
from flexarm_nodes.offline.batch_sim import LoopSpec
from flexarm_nodes.offline.ga_move import MoveProblem
from flexarm_nodes.offline.optimisers import GaSettings, OptimResult, run_ga, run_gradient

ROOT = Path(__file__).resolve().parent.parent


def ga_once(problem: MoveProblem, settings: GaSettings, bar: bool) -> OptimResult:
    pb = ProgressBar(settings.generations + 1, 'GA') if bar else None

    def progress(g: int, best: float, mean: float) -> None:
        if pb is not None:
            pb.update(g + 1, f'best={best:.3e} mean={mean:.3e}')
    lo, hi = problem.bounds
    r = run_ga(problem.fitness, lo, hi, settings, seed_individuals=np.zeros((1, problem.n)),
               on_generation=progress)
    if pb is not None:
        pb.close()
    return r


def own_operators_ms(settings: GaSettings, n: int, repeats: int) -> float:
    """ms per generation of the same operators (tournament, BLX-α, Gaussian mutation,
    clipping, elitism) written directly in numpy over the population: what an own GA
    would pay instead of DEAP's operators (median of repeats, random fitness values)."""
    s, P = settings, settings.population
    rng = np.random.default_rng(0)
    lo, hi = -np.ones(n), np.ones(n)
    sigma0 = s.sigma * (hi - lo)
    out = []
    for _ in range(repeats):
        X, f = rng.uniform(lo, hi, (P, n)), rng.random(P)
        t0 = time.perf_counter()
        sigma = sigma0.copy()
        for _g in range(s.generations):
            elite = X[np.argsort(f)[:s.elite]]
            m = P - s.elite
            cand = rng.integers(0, P, (m, s.tournament))
            kids = X[cand[np.arange(m), np.argmin(f[cand], axis=1)]].copy()
            a, b = kids[0:m - 1:2], kids[1:m:2]
            cross = rng.random(len(a)) < s.crossover
            g = (1 + 2 * s.alpha) * rng.random(a.shape) - s.alpha
            a2, b2 = (1 - g) * a + g * b, g * a + (1 - g) * b
            a[cross], b[cross] = a2[cross], b2[cross]
            kids[0:m - 1:2], kids[1:m:2] = a, b
            mut = (rng.random((m, 1)) < s.mutation) & (rng.random((m, n)) < s.gene_mutation)
            kids += mut * rng.normal(0.0, 1.0, (m, n)) * sigma
            np.clip(kids, lo, hi, out=kids)
            X = np.vstack([elite, kids])
            f = rng.random(P)
            sigma *= s.sigma_decay
        out.append((time.perf_counter() - t0) / s.generations * 1e3)
    return statistics.median(out)


def batch_speedup(problem: MoveProblem, D: np.ndarray, repeats: int) -> tuple[float, float]:
    """(median one-at-a-time / batch wall time, max |difference| of the fitness values)."""
    tb, ts, diff = [], [], 0.0
    for _ in range(repeats):
        t0 = time.perf_counter()
        fb = problem.fitness(D)
        t1 = time.perf_counter()
        fs = problem.fitness_one_at_a_time(D)
        t2 = time.perf_counter()
        tb.append(t1 - t0)
        ts.append(t2 - t1)
        diff = max(diff, float(np.max(np.abs(fb - fs))))
    return statistics.median(ts) / statistics.median(tb), diff


def plot(path: Path, r: OptimResult, quintic: float, grad: OptimResult) -> None:
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    g = np.arange(len(r.history_best))
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.semilogy(g, r.history_best / quintic, label='GA best')
    ax.semilogy(g, r.history_mean / quintic, label='GA mean', alpha=0.7)
    ax.axhline(1.0, color='k', ls=':', label='quintic')
    ax.axhline(grad.fitness / quintic, color='C3', ls='--',
               label=f'L-BFGS-B ({grad.evaluations} evaluations)')
    ax.set_xlabel('generation (population 50)')
    ax.set_ylabel('fitness / quintic fitness')
    ax.set_title('[OptPZT] move on piezo_link: GA convergence')
    ax.legend()
    ax.grid(True, which='both', alpha=0.3)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--repeats', type=int, default=3)
    ap.add_argument('--seed', type=int, default=0)
    ap.add_argument('--no-pzt', action='store_true', help='velocity loop only in the loop')
    ap.add_argument('--png', type=Path, default=ROOT / 'docs' / 'img' / 'ga_convergence.png')
    a = ap.parse_args()
    plant = build_plant('piezo_link')
    pzt = not a.no_pzt
    problem = MoveProblem(plant, loop=LoopSpec(pzt=pzt))
    settings = GaSettings(population=50, generations=60, seed=a.seed)
    q = problem.quintic_fitness
    print(f'piezo_link 0 -> pi/2 rad in {problem.move.duration:g} s, {problem.n} knots, '
          f'PZT feedback {"on" if pzt else "off"}; GA {settings.population} x '
          f'{settings.generations} generations (DEAP operators, batch fitness)')
    runs = [ga_once(problem, settings, bar=(i == 0)) for i in range(max(a.repeats, 1))]
    r = runs[0]
    ga_s = statistics.median(x.seconds for x in runs)
    ops_ms = statistics.median((x.seconds - x.fitness_seconds) for x in runs) \
        / (settings.generations + 1) * 1e3
    parts = problem.parts(r.x[None])
    qp = problem.parts(np.zeros((1, problem.n)))
    print(f'  GA: best {r.fitness:.4e} = {r.fitness / q:.3f} x quintic ({q:.4e}) after '
          f'{r.evaluations} evaluations, {ga_s:.2f} s (median of {len(runs)}); DEAP operators '
          f'{ops_ms:.2f} ms per generation = '
          f'{100 * (1 - statistics.median(x.fitness_seconds / x.seconds for x in runs)):.1f} '
          '% of the GA time')
    own_ms = own_operators_ms(settings, problem.n, max(a.repeats, 1))
    print(f'  the same operators in plain numpy: {own_ms:.2f} ms per generation (DEAP '
          f'{ops_ms:.2f} ms): an own GA would save at most '
          f'{(ops_ms - own_ms) * (settings.generations + 1) / 1e3:.3f} s of {ga_s:.2f} s')
    print(f'  parts [J·s]: move {parts.move[0]:.3e} (quintic {qp.move[0]:.3e}), residual '
          f'{parts.residual[0]:.3e} (quintic {qp.residual[0]:.3e}); peak |accel| '
          f'{parts.peak_acceleration[0]:.1f} rad/s² (limit {problem.spec.acceleration_limit:g},'
          f' feasible {bool(parts.feasible[0])}), peak |V| {parts.peak_voltage[0]:.0f} V '
          f'(command {parts.peak_voltage_command[0]:.0f} V), tail exact '
          f'{bool(parts.tail_exact[0])}')
    print(f'  deviations [mrad]: {np.round(1e3 * r.x).astype(int).tolist()}')
    lo, hi = problem.bounds
    grads = [run_gradient(problem.fitness, lo, hi, np.zeros(problem.n))
             for _ in range(max(a.repeats, 1))]
    g = grads[0]
    g_s = statistics.median(x.seconds for x in grads)
    winner = 'gradient' if g.fitness < r.fitness else 'GA'
    print(f'  L-BFGS-B from the quintic: {g.fitness:.4e} = {g.fitness / q:.3f} x quintic, '
          f'{g.evaluations} evaluations, {g_s:.2f} s ({g.status}); lower fitness: {winner}')
    D = np.random.default_rng(1).uniform(lo, hi, (settings.population, problem.n))
    speedup, diff = batch_speedup(problem, D, max(a.repeats, 1))
    print(f'  batch of {len(D)} vs one at a time: {speedup:.1f}x faster, max |Δfitness| '
          f'{diff:.1e}')
    off = MoveProblem(plant, loop=LoopSpec(pzt=False))
    on = MoveProblem(plant, loop=LoopSpec(pzt=True))
    zero = np.zeros(problem.n)
    print('  settling to 1 µε after the move [s] (cf. [OptPZT] Table 3 quintic 9.5, optimal '
          f'4.3, optimal+PZT 2.3): quintic {off.settling(zero):.2f}, quintic+PZT '
          f'{on.settling(zero):.2f}, GA move {off.settling(r.x):.2f}, GA move+PZT '
          f'{on.settling(r.x):.2f}, gradient move+PZT {on.settling(g.x):.2f}')
    plot(a.png, r, q, g)
    shown = a.png.relative_to(ROOT) if a.png.is_relative_to(ROOT) else a.png
    print(f'  convergence history: {shown}')
    print(f'ga_seconds={ga_s:.3f} best_fitness={r.fitness:.6g} quintic_fitness={q:.6g} '
          f'batch_speedup={speedup:.1f}')


if __name__ == '__main__':
    main()
