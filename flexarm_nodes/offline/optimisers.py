"""Optimisers over a batch fitness f(X) → (P,) on a box: a real-coded GA built from DEAP's
operators ([OptPZT] §3.3) and a gradient-based reference (scipy L-BFGS-B).

GA, per generation: tournament selection, blend crossover (BLX-α), Gaussian mutation with a
standard deviation that shrinks by `sigma_decay` per generation (children clipped to the
box), elitism; the whole offspring population is evaluated in one
call of f (a batch simulation), never one individual at a time. The initial population is
uniform in the box plus `seed_individuals` (e.g. δ = 0, the plain quintic), so the GA never
returns worse than them. DEAP's operators draw from a private `random.Random` seeded from
`GaSettings.seed` (ga_random.py), so runs are reproducible whatever else in the process
draws random numbers (a Dask worker's event loop does) and leave the caller's random state
alone.

Gradient: L-BFGS-B on the same f with forward-difference gradients whose n + 1 points are
evaluated as one batch.
"""
from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import scipy.optimize
from deap import base, tools

from flexarm_nodes.offline.ga_random import private_random
from flexarm_nodes.offline.knot_move import MoveSpecError
from flexarm_nodes.parameters import param

BatchFitness = Callable[[np.ndarray], np.ndarray]


@dataclass(frozen=True)
class GaSettings:
    """GA settings ([OptPZT] Table 2's kind: population, generations, crossover and
    mutation), seeded."""

    population: int = field(default=50, metadata=param(
        'individuals per generation', '', low=4, high=100000))
    generations: int = field(default=60, metadata=param(
        'generations after the initial population', '', low=0, high=100000))
    crossover: float = field(default=0.9, metadata=param(
        'probability that a pair is crossed (BLX-α)', '', low=0.0, high=1.0))
    alpha: float = field(default=0.3, metadata=param(
        'BLX-α: children drawn up to α times the parents\' distance beyond them', '',
        low=0.0, high=10.0))
    mutation: float = field(default=0.6, metadata=param(
        'probability that an individual is mutated', '', low=0.0, high=1.0))
    gene_mutation: float = field(default=0.5, metadata=param(
        'probability that a gene of a mutated individual changes', '', low=0.0, high=1.0))
    sigma: float = field(default=0.1, metadata=param(
        'initial standard deviation of the Gaussian mutation, fraction of the box width',
        '', low=0.0, high=10.0))
    sigma_decay: float = field(default=0.95, metadata=param(
        'factor applied to the mutation standard deviation after each generation', '',
        low=0.0, high=1.0))
    tournament: int = field(default=3, metadata=param(
        'tournament size of the selection', '', low=1, high=1000))
    elite: int = field(default=2, metadata=param(
        'best individuals carried over unchanged', '', low=0, high=1000))
    seed: int = field(default=0, metadata=param('random seed', '', low=0))

    def __post_init__(self) -> None:
        for name, lo in (('population', 4), ('generations', 0), ('tournament', 1),
                         ('elite', 0), ('seed', 0)):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < lo:
                raise MoveSpecError(f'{name} = {v!r}: expected an integer >= {lo}')
        if self.elite >= self.population:
            raise MoveSpecError(f'elite = {self.elite}: expected fewer than population '
                                f'= {self.population}')
        for name in ('crossover', 'mutation', 'gene_mutation', 'sigma_decay'):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and 0.0 <= v <= 1.0):
                raise MoveSpecError(f'{name} = {v!r}: expected a probability in [0, 1]')
        for name in ('alpha', 'sigma'):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise MoveSpecError(f'{name} = {v!r}: expected a finite value >= 0')


@dataclass(frozen=True)
class OptimResult:
    """x: best point; fitness: f(x); history_best / history_mean: per generation (GA; the
    first entry is the initial population) or per iteration (gradient); evaluations:
    points evaluated; seconds: wall time; fitness_seconds: of which inside f; status:
    'done' or the solver's message."""

    x: np.ndarray
    fitness: float
    history_best: np.ndarray
    history_mean: np.ndarray
    evaluations: int
    seconds: float
    fitness_seconds: float
    status: str = 'done'


class _Fitness(base.Fitness):
    weights = (-1.0,)


class _Individual(list):
    def __init__(self, values) -> None:
        super().__init__(values)
        self.fitness = _Fitness()


def _box(lower, upper) -> tuple[np.ndarray, np.ndarray]:
    lo, hi = np.asarray(lower, dtype=float).ravel(), np.asarray(upper, dtype=float).ravel()
    if lo.shape != hi.shape or lo.size == 0 or not (np.all(np.isfinite(lo))
                                                    and np.all(np.isfinite(hi))):
        raise MoveSpecError(f'bounds {lo.tolist()} / {hi.tolist()}: expected two finite '
                            'vectors of the same length')
    if np.any(lo >= hi):
        i = int(np.flatnonzero(lo >= hi)[0])
        raise MoveSpecError(f'bounds[{i}] = [{lo[i]:g}, {hi[i]:g}]: expected lower < upper')
    return lo, hi


def run_ga(f: BatchFitness, lower, upper, settings: GaSettings = GaSettings(), *,
           seed_individuals=(), on_generation: Callable[[int, float, float], None] | None
           = None) -> OptimResult:
    """Minimise the batch fitness f over the box [lower, upper] (module docstring).
    on_generation(g, best, mean) is called after each evaluated generation (g = 0: the
    initial population), e.g. for a progress bar. Raises MoveSpecError for a bad box."""
    lo, hi = _box(lower, upper)
    s = settings
    n = lo.size
    rng = np.random.default_rng(s.seed)
    t0 = time.perf_counter()
    t_fit = 0.0

    def evaluate(inds: list[_Individual]) -> np.ndarray:
        nonlocal t_fit
        t1 = time.perf_counter()
        vals = np.asarray(f(np.array(inds, dtype=float)), dtype=float)
        t_fit += time.perf_counter() - t1
        vals = np.where(np.isfinite(vals), vals, np.inf)
        for ind, v in zip(inds, vals):
            ind.fitness.values = (float(v),)
        return vals

    with private_random(s.seed) as rnd:
        X0 = lo + (hi - lo) * rng.random((s.population, n))
        seeds = np.atleast_2d(np.asarray(seed_individuals, dtype=float)) \
            if len(seed_individuals) else np.empty((0, n))
        X0[:min(len(seeds), s.population)] = np.clip(seeds[:s.population], lo, hi)
        pop = [_Individual(x) for x in X0.tolist()]
        vals = evaluate(pop)
        evals = len(pop)
        best_h, mean_h = [float(vals.min())], [float(np.mean(vals[np.isfinite(vals)]))]
        if on_generation is not None:
            on_generation(0, best_h[-1], mean_h[-1])
        sigma = (s.sigma * (hi - lo)).tolist()
        for g in range(1, s.generations + 1):
            elite = tools.selBest(pop, s.elite)
            chosen = tools.selTournament(pop, s.population - s.elite, tournsize=s.tournament)
            off = [_Individual(ind) for ind in chosen]
            for a, b in zip(off[::2], off[1::2]):
                if rnd.random() < s.crossover:
                    tools.cxBlend(a, b, s.alpha)
            for ind in off:
                if rnd.random() < s.mutation:
                    tools.mutGaussian(ind, 0.0, sigma, s.gene_mutation)
            for ind in off:
                ind[:] = np.clip(ind, lo, hi).tolist()
            sigma = [x * s.sigma_decay for x in sigma]
            vals = evaluate(off)
            evals += len(off)
            pop = [_Individual(ind) for ind in elite] + off
            for ind, e in zip(pop, elite):
                ind.fitness.values = e.fitness.values
            allv = np.array([ind.fitness.values[0] for ind in pop])
            best_h.append(float(allv.min()))
            mean_h.append(float(np.mean(allv[np.isfinite(allv)])))
            if on_generation is not None:
                on_generation(g, best_h[-1], mean_h[-1])
        best = tools.selBest(pop, 1)[0]
    return OptimResult(np.array(best, dtype=float), float(best.fitness.values[0]),
                       np.array(best_h), np.array(mean_h), evals,
                       time.perf_counter() - t0, t_fit)


def run_gradient(f: BatchFitness, lower, upper, x0, *, step: float = 1e-6,
                 max_iterations: int = 200) -> OptimResult:
    """L-BFGS-B from x0 on f over the box, forward differences of `step` evaluated as one
    batch of n + 1 points per gradient. The result's status is the solver's message."""
    lo, hi = _box(lower, upper)
    x0 = np.clip(np.asarray(x0, dtype=float).ravel(), lo, hi)
    if x0.size != lo.size:
        raise MoveSpecError(f'x0 has {x0.size} values: expected {lo.size}')
    n = lo.size
    evals = 0
    t_fit = 0.0
    hist: list[float] = []
    cache: dict[bytes, tuple[float, np.ndarray]] = {}

    def fg(x: np.ndarray) -> tuple[float, np.ndarray]:
        nonlocal evals, t_fit
        key = x.tobytes()
        if key not in cache:
            h = np.where(x + step <= hi, step, -step)
            X = np.vstack([x, x + np.diag(h)])
            t1 = time.perf_counter()
            v = np.asarray(f(X), dtype=float)
            t_fit += time.perf_counter() - t1
            evals += n + 1
            cache.clear()
            cache[key] = (float(v[0]), (v[1:] - v[0]) / h)
            hist.append(float(v[0]))
        return cache[key]

    t0 = time.perf_counter()
    res = scipy.optimize.minimize(fg, x0, jac=True, method='L-BFGS-B',
                                  bounds=list(zip(lo, hi)),
                                  options={'maxiter': int(max_iterations)})
    x = np.asarray(res.x, dtype=float)
    fx = float(f(x[None])[0])
    evals += 1
    h = np.minimum.accumulate(np.array(hist)) if hist else np.array([fx])
    return OptimResult(x, fx, h, np.array(hist) if hist else h, evals,
                       time.perf_counter() - t0, t_fit, str(res.message))
