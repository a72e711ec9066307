"""When does elasticity-aware planning pay off on tudora3? ([EAMPC] experiment 3, varied)

Each case runs the whole cascade in one process (control/closed_loop.run_closed_loop: the
finite-segment tudora3 plant through the sim core at 500 Hz, the velocity PI with gravity
feed-forward, strain feedback ξ = k·σ(q)·δ of control/strain_feedback.py, and the MPC stepped
on the measured q every 50 ms, as the mpc_planner node does in lockstep) twice: with the
plane-1 hit at t = 0 and without it. The motion is [EAMPC] Table 2 experiment 3 (joint 1
from −π/2 to π/2 at q2 = −π/2, where the geometric metric says plane 1 is uncontrollable) at
elbow angle q3 and with tip payload m:

- hit: the upper arm's passive joints turned uniformly from their static equilibrium so that
  gauge 1 reads `strain0` µε more (the tudora_exp3 scenario's start);
- the disturbance's own response d = δ₁,hit − δ₁,quiet (same seed: the sensor noise cancels);
  its first-passage decay time T₁₀ to 10 % of the hit and decay rate σ
  (metrics/decay.py), aware vs conventional;
- the move's total residual vibration: RMS over the whole hit run of both gauges' dynamic
  strain (strain minus the plant's static strain ε_s(q) at the measured configuration), and
  the same for the quiet run (what the motion itself excites, the hit aside);
- time to reach: first ‖q − goal‖∞ < 0.01 rad.
The decay window W is one period of the lowest clamped mode at the start configuration.

Varied: q3, payload, the strain-feedback gains (`GAINS`: [EAMPC] Table 1 with the gain
schedule, Table 1 fixed, the ideal-loop study's weaker k_11 alone, off), the metric
(geometric |cos q2|, [EAMPC] eq. 20, or the model-based coupling, planning/model_metric.py)
and β. β = 0 is the conventional planner.
"""
from __future__ import annotations

import copy
import math
from collections.abc import Callable, Iterable
from dataclasses import dataclass

import numpy as np

from flexarm_nodes.control.cascade import LawSettings
from flexarm_nodes.control.closed_loop import RunResult, RunSpec, run_closed_loop
from flexarm_nodes.metrics.decay import isolated_decay
from flexarm_nodes.planning.mpc import MpcPlanner
from flexarm_nodes.planning.settings import MpcSettings

TABLE1_GAINS = (0.0022, 0.0, 0.0, 0.0, 0.0, -0.0075)   # k_11, k_32 [rad/s/µε], [EAMPC] Table 1
#: k_11 alone as bench/mpc_metric_study.py's ideal-inner-loop model uses it: 10 % added damping
#: of the plane-1 mode at q2 = 0 (vibration_study.tune_k11(tudora3, (−π/2, 0, π/2), 0.1))
IDEAL_STUDY_K11 = 3.88e-4


@dataclass(frozen=True)
class Gains:
    """A strain-feedback setting: label, gains k (3 x 2, row-major), schedule on/off."""

    label: str
    k: tuple[float, ...]
    schedule: bool

    def law(self) -> LawSettings:
        if not any(self.k):
            return LawSettings(law='off')
        return LawSettings(law='strain_feedback', strain_gains=self.k,
                           strain_gain_schedule=self.schedule)


GAINS = {'scheduled': Gains('Table 1, scheduled', TABLE1_GAINS, True),
         'fixed': Gains('Table 1, fixed', TABLE1_GAINS, False),
         'ideal_k11': Gains('k_11 of the ideal-loop study, fixed', (IDEAL_STUDY_K11,) +
                            (0.0,) * 5, False),
         'off': Gains('no strain feedback', (0.0,) * 6, False)}


@dataclass(frozen=True)
class Planner:
    """metric 'geometric' or 'model'; beta = 0: conventional."""

    metric: str
    beta: float

    @property
    def label(self) -> str:
        return 'conventional' if self.beta == 0 else f'{self.metric} β={self.beta:g}'


CONVENTIONAL = Planner('geometric', 0.0)


@dataclass(frozen=True)
class Case:
    q3: float         # elbow angle [rad] (start and goal)
    payload: float    # tip mass on the forearm [kg]
    gains: str        # key of GAINS
    planner: Planner


@dataclass(frozen=True)
class Row:
    case: Case
    decay_s: float          # T₁₀ of the isolated plane-1 response [s] (inf: never)
    decay_rate: float       # σ [1/s]
    hit_peak: float         # a₀ [µε]
    vibration_rms: float    # dynamic strain, both gauges, whole hit run [µε]
    motion_rms: float       # the same without the hit: what the motion itself excites [µε]
    reach_s: float          # time to reach [s] (nan: never)
    q2_min: float           # range of the shoulder angle q2 over the hit run [rad]
    q2_max: float


def tudora3_with_payload(payload: float, seed: int = 0):
    """tudora3 with its forearm tip mass set to `payload` kg (inertia scaled with the mass
    from the shipped 0.3 kg, 1e-4 kg·m²). Raises ValueError for a negative payload."""
    from flexarm_nodes.models.finite_segment_plant import build
    from flexarm_nodes.models.plant import check_plant
    from flexarm_nodes.models.spec import Fields, load_robot_fields

    if not (payload >= 0.0 and math.isfinite(payload)):
        raise ValueError(f'payload = {payload!r} kg: must be finite and >= 0')
    fields, path = load_robot_fields('tudora3')
    data = copy.deepcopy(fields.data)
    tip = next(j['link']['tip'] for j in data['joints'] if j['link']['name'] == 'forearm')
    tip['mass'] = float(payload)
    tip['inertia'] = [1e-4 * payload / 0.3] * 3 + [0, 0, 0]
    plant = build(Fields(data, '', path.name), path, seed)
    check_plant(plant)
    return plant


def plane1_hit(plant, q0, strain0: float = 50.0) -> np.ndarray:
    """Elastic coordinates at q0: static equilibrium plus the upper arm's passive joints
    turned uniformly so that gauge 1 reads `strain0` µε more."""
    plant.reset(q0)
    rest = np.asarray(plant.elastic_rest(q0), dtype=float)
    base = float(plant.strain()[0])
    upper = np.array([n.startswith('upper_arm') for n in plant.elastic_names], dtype=float)
    probe = 1e-3
    plant.set_elastic_state(rest + probe * upper)
    per = (float(plant.strain()[0]) - base) / probe
    plant.reset(q0)
    if per == 0.0:
        raise ValueError('plane1_hit: gauge 1 does not see the upper arm')
    return rest + (strain0 / per) * upper


def build_planner(plant, chain, planner: Planner) -> MpcPlanner:
    settings = MpcSettings(beta=planner.beta, metric=planner.metric)
    c_C = None
    if planner.metric == 'model':
        from flexarm_nodes.planning.model_metric import ModelMetric

        c_C = ModelMetric.from_plant(plant, settings).function()
    return MpcPlanner(settings, chain, c_C).setup()


def run_move(plant, mpc: MpcPlanner, q0, goal, gains: Gains, duration: float,
             elastic0=None) -> RunResult:
    """One closed-loop run of the move (module docstring), the planner fresh from q0."""
    mpc.reset()
    mpc.set_goal(goal)

    def plan(t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        return mpc.step(q, velocity=v).u0

    spec = RunSpec(duration=duration, q0=tuple(q0),
                   elastic0=None if elastic0 is None else tuple(elastic0), planner=plan,
                   reference_period=mpc.settings.dt, gravity_feedforward=True,
                   law=gains.law())
    return run_closed_loop(plant, spec)


def dynamic_strain(plant, run: RunResult, every: int = 10) -> np.ndarray:
    """Gauge strain minus the plant's static strain ε_s(q(t)) at the measured configuration
    (evaluated every `every` samples, linearly interpolated between): the vibration alone."""
    idx = np.unique(np.r_[np.arange(0, len(run.t), every), len(run.t) - 1])
    static = np.array([plant.static_strain(run.q[i]) for i in idx])
    cols = [np.interp(run.t, run.t[idx], static[:, g]) for g in range(static.shape[1])]
    return run.strain - np.column_stack(cols)


def row_from_runs(case: Case, plant, hit: RunResult, quiet: RunResult, goal,
                  window: float, reach_tol: float = 0.01) -> Row:
    """The figures of one case from its hit and quiet runs (module docstring)."""
    d = hit.strain[:, 0] - quiet.strain[:, 0]
    dec = isolated_decay(hit.t, d, 0.0, 0.1, window)
    err = np.max(np.abs(hit.q - np.asarray(goal)), axis=1)
    inside = np.flatnonzero(err < reach_tol)
    reach = float(hit.t[inside[0]]) if inside.size else math.nan
    vib = float(np.sqrt(np.mean(dynamic_strain(plant, hit) ** 2)))
    motion = float(np.sqrt(np.mean(dynamic_strain(plant, quiet) ** 2)))
    return Row(case, dec.decay_time_s, dec.decay_rate, dec.peak, vib, motion, reach,
               float(hit.q[:, 1].min()), float(hit.q[:, 1].max()))


def experiment3(q3: float) -> tuple[np.ndarray, np.ndarray]:
    """[EAMPC] Table 2 experiment 3 at elbow angle q3: (start, goal)."""
    half = math.pi / 2
    return np.array([-half, -half, q3]), np.array([half, -half, q3])


def grid(q3s: Iterable[float], payloads: Iterable[float], gains: Iterable[str],
         planners: Iterable[Planner]) -> list[Case]:
    """Every combination; the conventional planner first in each (q3, payload, gains)."""
    ps = [CONVENTIONAL] + [p for p in planners if p.beta != 0]
    return [Case(q3, m, g, p) for m in payloads for q3 in q3s for g in gains for p in ps]


def run_study(cases: list[Case], duration: float = 13.0, strain0: float = 50.0,
              progress: Callable[[int, str], None] | None = None) -> list[Row]:
    """Run every case (plants and planners built once per payload); `progress(i, note)`
    after each case."""
    rows: list[Row] = []
    plants: dict[float, object] = {}
    planners: dict[tuple[float, Planner], MpcPlanner] = {}
    for i, case in enumerate(cases):
        if case.payload not in plants:
            plants[case.payload] = tudora3_with_payload(case.payload)
        plant = plants[case.payload]
        key = (case.payload, case.planner)
        if key not in planners:
            planners[key] = build_planner(plant, plant.kinematics(), case.planner)
        mpc = planners[key]
        q0, goal = experiment3(case.q3)
        hit0 = plane1_hit(plant, q0, strain0)
        gains = GAINS[case.gains]
        hit = run_move(plant, mpc, q0, goal, gains, duration, hit0)
        quiet = run_move(plant, mpc, q0, goal, gains, duration)
        window = 1.0 / float(plant.natural_frequencies(q0)[0])
        rows.append(row_from_runs(case, plant, hit, quiet, goal, window))
        if progress is not None:
            progress(i + 1, f'q3={case.q3:.2f} m={case.payload:g} {case.gains} '
                     f'{case.planner.label}')
    return rows


def ratio(a: float, b: float) -> float:
    """a / b for the tables: nan where undefined, inf / inf = 1."""
    if math.isinf(a) and math.isinf(b):
        return 1.0
    if not (math.isfinite(b) and b > 0):
        return math.nan
    return a / b
