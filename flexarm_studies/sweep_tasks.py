"""The tasks of `flexarm sweep` (docs/sweeps.md): one restart, grid point or draw each, as a
frozen, picklable value; :func:`run_task` turns one into a table row (a dict of scalars,
the same keys in the same order for every task of a kind). A task is deterministic: its
numbers follow from its fields alone (seeds from flexarm_nodes.offline.sweep_spec.task_seed),
so any executor, worker or completion order gives the same row. A task runs with one BLAS
thread (threadpoolctl): OpenBLAS's sums differ in the last bits between thread counts (the
residual energies of a model-error draw did, 1 ulp in 44 of 200 rows, between the local
pool and Dask workers, whose nanny starts them with OPENBLAS_NUM_THREADS=1), and the
executor's processes are the parallelism.

- ga_restarts ([OptPZT] §3.3): the GA-optimised 0 → π/2 rad move in 0.5 s on piezo_link
  (flexarm_nodes/offline/ga_move.py) from one GA seed; fitness against the plain quintic.
- delay_map ([DelayKF] §5.2–5.3): the RMS ratio of the tip acceleration, hybrid law against
  no control, on fem_link under the two-tone torque of paper_runs.fem_rms_ratios, for one
  (delay h, Q0, R).
- model_error: the quintic and/or the GA move of the nominal model run on a mismatched
  piezo_link (flexarm_nodes/offline/plant_mismatch.py) with the nominal controller
  (PI gains tuned for the nominal joint inertia): vibration energy during and after the
  move, settling time of the root strain to 1 µε.
"""
from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from threadpoolctl import threadpool_limits

from flexarm_nodes.control.cascade import LawSettings
from flexarm_nodes.control.closed_loop import RunSpec, rms_ratio, run_closed_loop, settling_time
from flexarm_nodes.models.registry import build_plant
from flexarm_nodes.offline.batch_sim import LoopSpec, PiezoLinkBatch
from flexarm_nodes.offline.ga_move import FitnessSpec, MoveProblem
from flexarm_nodes.offline.knot_move import KnotBasis, KnotMove
from flexarm_nodes.offline.optimisers import GaSettings, run_ga
from flexarm_nodes.offline.plant_mismatch import PlantMismatch, mismatched_plant
from flexarm_nodes.offline.sweep_spec import (
    DelayMapSpec,
    GaRestartsSpec,
    ModelErrorSpec,
    SweepSpec,
    task_rng,
    task_seed,
)
from flexarm_studies.paper_runs import fem_estimator_settings, fem_excitation

#: simulated time after the start of a move for its settling time [s] (MoveProblem.settling)
SETTLING_HORIZON = 12.0
#: settling threshold of the root strain [µε] ([OptPZT]'s 0.1 V)
SETTLING_THRESHOLD = 1.0
ROBOT_MOVE = 'piezo_link'
ROBOT_DELAY = 'fem_link'


@dataclass(frozen=True)
class GaRestartTask:
    index: int
    seed: int
    population: int
    generations: int
    pzt: bool
    settling: bool


@dataclass(frozen=True)
class DelayPointTask:
    index: int
    seed: int
    delay: int
    q0: float
    r: float
    duration: float
    settle: float
    feedforward: bool
    lqr_cost: str = 'delay_free'


@dataclass(frozen=True)
class ModelErrorTask:
    index: int
    seed: int
    frequency_factor: float
    damping_factor: float
    payload: float
    moves: tuple[str, ...]
    deviations: tuple[tuple[float, ...], ...]     # knot deviations [rad], one per move
    pzt: bool
    settling: bool


Task = GaRestartTask | DelayPointTask | ModelErrorTask


# ---------------------------------------------------------------------- building the tasks
def nominal_ga_move(spec: SweepSpec, on_generation: Callable[[int, float, float], None]
                    | None = None) -> tuple[float, ...]:
    """The GA-optimised knot deviations [rad] for the nominal piezo_link of a model_error
    sweep (population × generations of the spec, GA seed = the spec's base seed)."""
    s = spec.study
    problem = MoveProblem(build_plant(ROBOT_MOVE), loop=LoopSpec(pzt=s.pzt))
    lo, hi = problem.bounds
    r = run_ga(problem.fitness, lo, hi, GaSettings(population=s.population,
                                                  generations=s.generations,
                                                  seed=spec.seed % 2**32),
               seed_individuals=np.zeros((1, problem.n)), on_generation=on_generation)
    return tuple(float(x) for x in r.x)


def build_tasks(spec: SweepSpec, ga_move: tuple[float, ...] | None = None) -> list[Task]:
    """Every task of the sweep, in table order. model_error with the 'ga' move needs
    `ga_move` (nominal_ga_move); ValueError without it."""
    s, base = spec.study, spec.seed
    if isinstance(s, GaRestartsSpec):
        return [GaRestartTask(i, task_seed(base, i), s.population, s.generations, s.pzt,
                              s.settling) for i in range(s.restarts)]
    if isinstance(s, DelayMapSpec):
        grid = [(h, q0, r) for r in s.r for q0 in s.q0 for h in s.delays]
        return [DelayPointTask(i, base % 2**32, h, q0, r, s.duration, s.settle, s.feedforward,
                               s.lqr_cost) for i, (h, q0, r) in enumerate(grid)]
    if not isinstance(s, ModelErrorSpec):
        raise TypeError(f'{type(s).__name__}: not a sweep kind')
    n = KnotMove().n_knots
    devs = []
    for m in s.moves:
        if m == 'ga' and ga_move is None:
            raise ValueError("model_error with the 'ga' move: pass ga_move (nominal_ga_move)")
        devs.append(tuple(ga_move) if m == 'ga' else (0.0,) * n)
    tasks = []
    x = s.frequency_pct / 100.0
    for i in range(s.draws):
        rng = task_rng(base, i)
        f = float(rng.uniform(1.0 - x, 1.0 + x))
        d = float(rng.uniform(*s.damping))
        p = float(rng.uniform(*s.payload))
        tasks.append(ModelErrorTask(i, task_seed(base, i), f, d, p, s.moves, tuple(devs),
                                    s.pzt, s.settling))
    return tasks


# ---------------------------------------------------------------------- running one task
def run_ga_restart(t: GaRestartTask) -> dict:
    problem = MoveProblem(build_plant(ROBOT_MOVE), loop=LoopSpec(pzt=t.pzt))
    lo, hi = problem.bounds
    r = run_ga(problem.fitness, lo, hi, GaSettings(population=t.population,
                                                  generations=t.generations, seed=t.seed),
               seed_individuals=np.zeros((1, problem.n)))
    parts = problem.parts(r.x[None])
    q = problem.quintic_fitness
    row = {'restart': t.index, 'seed': t.seed, 'best_fitness': r.fitness,
           'quintic_fitness': q, 'fitness_ratio': r.fitness / q,
           'evaluations': r.evaluations,
           'peak_acceleration': float(parts.peak_acceleration[0]),
           'peak_voltage': float(parts.peak_voltage[0]), 'feasible': bool(parts.feasible[0]),
           'settling_s': problem.settling(r.x, SETTLING_THRESHOLD, SETTLING_HORIZON)
           if t.settling else math.nan}
    row.update({f'delta_{k}': float(v) for k, v in enumerate(r.x)})
    return row


def run_delay_point(t: DelayPointTask) -> dict:
    plant = build_plant(ROBOT_DELAY)
    exc, _ = fem_excitation(plant)
    base = dict(duration=t.duration, excitation=exc, pi_enabled=False, seed=t.seed)
    off = run_closed_loop(plant, RunSpec(**base))
    res = run_closed_loop(plant, RunSpec(**base, law=LawSettings(
        law='lqr_hybrid', lqr_q0=t.q0, lqr_r=t.r, lqr_delay_steps=t.delay,
        lqr_cost=t.lqr_cost, feedforward=t.feedforward, estimator=fem_estimator_settings())))
    m = off.t >= t.settle
    return {'point': t.index, 'seed': t.seed, 'delay': t.delay, 'q0': t.q0, 'r': t.r,
            'feedforward': t.feedforward, 'lqr_cost': t.lqr_cost,
            'rms_ratio': rms_ratio(res.accel[m, 1], off.accel[m, 1]),
            'peak_voltage': float(np.max(np.abs(res.pzt)))}


def run_model_error(t: ModelErrorTask) -> dict:
    nominal = build_plant(ROBOT_MOVE)
    true = mismatched_plant(nominal, PlantMismatch(t.frequency_factor, t.damping_factor,
                                                   t.payload))
    loop = LoopSpec(pzt=t.pzt)
    batch = PiezoLinkBatch(true, loop, gain_inertia=float(nominal.M[0, 0]))
    move, dt = KnotMove(), loop.dt
    n_move = int(math.ceil(move.duration / dt - 1e-9))
    horizon = SETTLING_HORIZON if t.settling else move.duration + FitnessSpec().residual_window
    ts = np.arange(int(round(horizon / dt))) * dt
    q, v, _ = KnotBasis(move, ts).evaluate(np.array(t.deviations, dtype=float))
    r = batch.simulate(q, v, move.q_start, record=t.settling)
    e_move = r.energy[:, :n_move].sum(axis=1) * dt
    e_res = r.energy[:, n_move:].sum(axis=1) * dt + batch.tail_energy(r.final)
    row = {'draw': t.index, 'seed': t.seed, 'frequency_factor': t.frequency_factor,
           'damping_factor': t.damping_factor, 'payload': t.payload,
           'first_frequency_hz': float(true.natural_frequencies()[0])}
    for i, m in enumerate(t.moves):
        row[f'{m}_move_energy'] = float(e_move[i])
        row[f'{m}_residual_energy'] = float(e_res[i])
        row[f'{m}_settling_s'] = settling_time(ts, r.strain[i], SETTLING_THRESHOLD,
                                               move.duration) if t.settling else math.nan
        row[f'{m}_peak_voltage'] = float(r.peak_voltage[i])
    return row


_RUN: dict[type, Callable[[Task], dict]] = {
    GaRestartTask: run_ga_restart, DelayPointTask: run_delay_point,
    ModelErrorTask: run_model_error}


def run_task(task: Task) -> dict:
    """One table row for `task` (module docstring). TypeError for anything but a task."""
    run = _RUN.get(type(task))
    if run is None:
        raise TypeError(f'{type(task).__name__}: not a sweep task')
    with threadpool_limits(limits=1):
        return run(task)
