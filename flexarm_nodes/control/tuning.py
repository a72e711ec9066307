"""Batch-simulation tuning of the strain-feedback gains ([EAMPC] §2: k_{j,i} tuned by a
genetic algorithm during movements around the configuration of highest controllability).

1. Configuration: the grid point (within the joint limits) maximising Σ_i max_j f_{j,i}(q),
   the geometric controllability ([EAMPC] eq. 9), nearest to the start configuration.
2. Pairs: for each vibration plane i (gauge i) the joint j with the largest f_{j,i} there
   (ties: the joint nearest to the plane, as k_{3,2} in [EAMPC] Table 1).
3. Fitness of a gain vector: Σ_i E_i / E_i(0), the residual vibration energy
   E_i = ∫ δ_i² dt of each tuned plane after a short rest-to-rest move of every tuned joint
   (trapezoidal velocity, within the limits), relative to the same move without damping;
   simulated in-process (:mod:`.closed_loop`). Lower is better; zero gains score P.
4. GA (real-coded): tournament selection, blend crossover (BLX-α), Gaussian mutation,
   elitism; seeded, so a run is reproducible.
"""
from __future__ import annotations

import itertools
from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np

from flexarm_nodes.control.closed_loop import RunResult, RunSpec, decay_rate, run_closed_loop
from flexarm_nodes.control.errors import ControlConfigError
from flexarm_nodes.models.kinematics import geometric_controllability
from flexarm_nodes.models.plant import Plant
from flexarm_nodes.models.robot_facts import gauge_noise_floor, position_limits


@dataclass(frozen=True)
class GaSettings:
    """population, generations, elite count, BLX-α, mutation std (fraction of the range),
    tournament size, seed."""

    population: int = 10
    generations: int = 6
    elite: int = 2
    alpha: float = 0.5
    mutation: float = 0.15
    tournament: int = 2
    seed: int = 0


@dataclass(frozen=True)
class TuneResult:
    q: np.ndarray
    pairs: tuple[tuple[int, int], ...]      # (joint j, gauge i)
    gains: np.ndarray                       # (n_joints, n_gauges)
    fitness: float
    baseline_fitness: float
    decay: np.ndarray                       # per tuned gauge, tuned gains [1/s]
    baseline_decay: np.ndarray              # per tuned gauge, zero gains [1/s]
    evaluations: int
    history: tuple[float, ...]


def best_configuration(plant: Plant, q_start=None, points: int = 9) -> np.ndarray:
    """Grid point of highest total geometric controllability, nearest to q_start."""
    n = plant.n_joints
    q0 = np.zeros(n) if q_start is None else np.asarray(q_start, dtype=float)
    chain = plant.kinematics()
    if chain is None:
        return q0
    lim = position_limits(plant)      # a grid over the whole turn where a joint has none
    lim = np.where(np.isfinite(lim), lim, np.array([-np.pi, np.pi]))
    axes = [np.union1d(np.linspace(lo, hi, points), [min(max(q0[j], lo), hi)])
            for j, (lo, hi) in enumerate(lim)]
    best, best_key = q0, None
    for q in itertools.product(*axes):
        q = np.array(q)
        score = float(np.sum(np.max(geometric_controllability(chain, q), axis=0)))
        key = (round(score, 9), -float(np.linalg.norm(q - q0)))
        if best_key is None or key > best_key:
            best, best_key = q, key
    return best


def tuning_pairs(plant: Plant, q) -> tuple[tuple[int, int], ...]:
    """(joint, gauge) per gauge: the most effective joint on that gauge's plane at q."""
    n_g = len(plant.gauge_names)
    chain = plant.kinematics()
    if chain is None:
        F = np.ones((plant.n_joints, n_g))
    else:
        F = geometric_controllability(chain, q)
    pairs = []
    for i in range(min(n_g, F.shape[1])):
        col = F[:, i]
        if col.max() <= 0:
            continue
        j = int(np.flatnonzero(col >= col.max() - 1e-9)[-1])
        pairs.append((j, i))
    if not pairs:
        raise ControlConfigError(f'{plant.name}: no joint can damp any vibration plane')
    return tuple(pairs)


def move_reference(n: int, joints, v: float, a: float, t_move: float
                   ) -> Callable[[float], np.ndarray]:
    """μ(t): trapezoidal rest-to-rest velocity on `joints` (peak v, ramps at a)."""
    t_ramp = min(v / a, t_move / 2)
    v_peak = a * t_ramp

    def mu(t: float) -> np.ndarray:
        out = np.zeros(n)
        if 0 <= t < t_move:
            s = min(t, t_move - t, t_ramp)
            out[list(joints)] = v_peak * s / t_ramp
        return out
    return mu


def residual_energy(r: RunResult, t_from: float, gauges) -> float:
    m = r.t >= t_from
    e = 0.0
    dt = float(np.median(np.diff(r.t)))
    for i in gauges:
        x = r.strain[m, i]
        e += float(np.sum((x - np.mean(x)) ** 2) * dt)
    return e


def tune_strain_gains(plant: Plant, base: RunSpec, *, k_max: float = 0.01,
                      ga: GaSettings = GaSettings(), move_velocity: float = 0.3,
                      move_time: float = 1.0, q: np.ndarray | None = None,
                      progress: Callable[[int, float], None] | None = None) -> TuneResult:
    """Run the GA of the module docstring; `base` gives duration, PI and limit settings."""
    q = best_configuration(plant) if q is None else np.asarray(q, dtype=float)
    pairs = tuning_pairs(plant, q)
    nj, ng = plant.n_joints, len(plant.gauge_names)
    a = float(np.min(base.limits.acceleration_max)) if base.limits.acceleration_max else 1.0
    mu = move_reference(nj, sorted({j for j, _ in pairs}), move_velocity, a, move_time)
    gauges = [i for _, i in pairs]
    evaluations = 0

    def gains_of(x) -> np.ndarray:
        G = np.zeros((nj, ng))
        for (j, i), k in zip(pairs, x):
            G[j, i] = k
        return G

    def simulate(x) -> RunResult:
        nonlocal evaluations
        evaluations += 1
        law = replace(base.law, law='strain_feedback',
                      strain_gains=tuple(gains_of(x).reshape(-1)))
        return run_closed_loop(plant, replace(base, q0=tuple(q), reference=mu,
                                              reference_period=0.002, law=law))

    zero = simulate(np.zeros(len(pairs)))
    scale = [max(residual_energy(zero, move_time, [i]), 1e-12) for i in gauges]

    def fitness(x) -> float:
        r = simulate(x)
        if not np.all(np.isfinite(r.strain)):
            return float('inf')
        return float(sum(residual_energy(r, move_time, [i]) / e0
                         for i, e0 in zip(gauges, scale)))

    rng = np.random.default_rng(ga.seed)
    d = len(pairs)
    lo, hi = -k_max * np.ones(d), k_max * np.ones(d)
    pop = rng.uniform(lo, hi, size=(ga.population, d))
    pop[0] = 0.0
    fit = np.array([fitness(x) for x in pop])
    baseline = float(fit[0])
    history = [float(fit.min())]
    for gen in range(ga.generations):
        order = np.argsort(fit)
        new = [pop[i].copy() for i in order[:ga.elite]]
        while len(new) < ga.population:
            parents = []
            for _ in range(2):
                c = rng.choice(ga.population, size=ga.tournament, replace=False)
                parents.append(pop[c[np.argmin(fit[c])]])
            p1, p2 = parents
            span = np.abs(p1 - p2)
            child = rng.uniform(np.minimum(p1, p2) - ga.alpha * span,
                                np.maximum(p1, p2) + ga.alpha * span)
            child += rng.normal(0.0, ga.mutation * (hi - lo)) * (rng.random(d) < 0.5)
            new.append(np.clip(child, lo, hi))
        pop = np.array(new)
        fit = np.array([fit[order[i]] if i < ga.elite else fitness(pop[i])
                        for i in range(ga.population)])
        history.append(float(fit.min()))
        if progress is not None:
            progress(gen + 1, float(fit.min()))
    best = pop[int(np.argmin(fit))]
    r_best, r_zero = simulate(best), zero
    floor = 3.0 * max(gauge_noise_floor(plant, 0.5), 0.05)

    def decays(r: RunResult) -> np.ndarray:
        return np.array([decay_rate(r.t, r.strain[:, i], move_time, floor) for i in gauges])

    return TuneResult(q, pairs, gains_of(best), float(fit.min()), baseline, decays(r_best),
                      decays(r_zero), evaluations, tuple(history))
