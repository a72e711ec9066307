"""[OptPZT] Table 3 on piezo_link: quintic vs GA-optimised vs GA-optimised + PZT, plus ZV /
ZVD / EI-shaped quintics, on the plant the optimiser planned on and on a "real rig".

The move is the paper's: 0 → π/2 rad in 0.5 s (:class:`~flexarm_nodes.offline.knot_move.KnotMove`
defaults). The GA (:func:`~flexarm_nodes.offline.optimisers.run_ga`, fixed seed) optimises
the knot deviations once, on the optimiser's model: the nominal piezo_link with the hub
following the plan exactly and the L-type PZT feedback in the loop — [OptPZT] §4 simulates
the link with the joint angle prescribed and the actuators' feedback in the equations of
motion (§3 takes "the system as a whole"), and §5 blames the experiment's remaining
vibration on the joint not tracking "as assumed" and on the model's error. Every move is
then run on two plants:

- (a) the optimiser's model itself (the paper's simulation): hub exact, nominal modes;
- (b) a rig: the first clamped frequency +5 %, every modal damping ratio × 1.5
  (:func:`~flexarm_nodes.offline.perturbed_plant.perturbed_piezo_link`) and the hub driven by
  the 10 Hz PI velocity loop (:class:`~flexarm_nodes.offline.batch_sim.PiezoLinkBatch`, as
  `flexarm cascade` sets it), the paper's experiment.

Figures per move (the paper's, after the joint motion): residual peak = max |V_gauge| after
the move's end, V_gauge = 0.1 V/µε × root strain (the strain amplifier of
config/robots/piezo_link.yaml's gauge), also in % of the quintic's on the same plant;
settling = time after the move's end at which |V_gauge| last exceeds 0.1 V; added time =
the move's extra duration (a shaper's length; 0 for the knot moves). Shapers are designed on
the optimiser's model's first clamped mode (f₁, ζ₁). Rows only; text in
:mod:`.optpzt_table3_text`.
"""
from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from flexarm_nodes.control.closed_loop import settling_time
from flexarm_nodes.errors import ConfigError
from flexarm_nodes.models.registry import build_plant
from flexarm_nodes.offline import shapers
from flexarm_nodes.offline.batch_sim import LoopSpec
from flexarm_nodes.offline.ga_move import MoveProblem
from flexarm_nodes.offline.knot_move import KnotBasis, KnotMove
from flexarm_nodes.offline.optimisers import GaSettings, OptimResult, run_ga
from flexarm_nodes.offline.perturbed_plant import clamped_modes, perturbed_piezo_link
from flexarm_nodes.offline.prescribed_hub import batch_for
from flexarm_nodes.parameters import META_KEY, param

#: [OptPZT] Table 3 (experiment): settling to 0.1 V [s] and the residual peak of the optimal
#: move with the PZT [V], "less than 10 percent" of the quintic's
OPTPZT_TABLE3 = {'quintic': 9.5, 'optimal': 4.3, 'optimal+pzt': 2.3,
                 'residual_optimal+pzt_volts': 0.72, 'residual_fraction_below': 0.10}
#: gauge volts per µε: the strain amplifier of piezo_link's root gauge (its robot file)
GAUGE_VOLTS_PER_MICROSTRAIN = 0.1
#: [OptPZT]'s settling threshold on the gauge voltage [V]
SETTLE_VOLTS = 0.1
SHAPER_KINDS = ('ZV', 'ZVD', 'EI')


class Table3SpecError(ConfigError):
    """A Table 3 study setting is invalid; the message names it and the accepted range."""


@dataclass(frozen=True)
class Table3Settings:
    """The study's settings (module docstring); the GA's in `ga`."""

    ga: GaSettings = field(default_factory=GaSettings)
    horizon: float = field(default=15.0, metadata=param(
        'simulated time of each evaluation run', 's', low=2.0, high=120.0))
    freq_scale: float = field(default=1.05, metadata=param(
        'case (b): first clamped frequency of the plant / the model\'s', '', low=0.5,
        high=2.0))
    damping_scale: float = field(default=1.5, metadata=param(
        'case (b): modal damping ratio of the plant / the model\'s', '', low=0.0, high=20.0))
    bandwidth_hz: float = field(default=10.0, metadata=param(
        'case (b): PI velocity-loop bandwidth of the hub', 'Hz', low=0.01, high=200.0))
    vtol: float = field(default=0.05, metadata=param(
        'EI shaper vibration tolerance', '', low=0.01, high=0.1))

    def __post_init__(self) -> None:
        for name in ('horizon', 'freq_scale', 'damping_scale', 'bandwidth_hz', 'vtol'):
            spec = type(self).__dataclass_fields__[name].metadata[META_KEY]
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) \
                    or not spec.low <= v <= spec.high:
                raise Table3SpecError(f'{name} = {v!r}: expected a value in '
                                      f'[{spec.low:g}, {spec.high:g}]'
                                      + (f' {spec.unit}' if spec.unit else ''))


@dataclass(frozen=True)
class Table3Row:
    """One move on one plant. case: 'a' or 'b'; move: 'quintic', 'GA', 'ZV', 'ZVD', 'EI';
    pzt: the L-type feedback on; residual_peak: max |V_gauge| after the move's end [V];
    residual_percent: of the quintic's (no PZT) on the same plant [%]; settling: after the
    move's end [s] (inf: not within the horizon); added: extra move time [s]; peak_voltage:
    max |PZT voltage| [V]."""

    case: str
    move: str
    pzt: bool
    residual_peak: float
    residual_percent: float
    settling: float
    added: float
    peak_voltage: float

    @property
    def label(self) -> str:
        name = self.move if self.move in ('quintic', 'GA') else f'{self.move}-shaped quintic'
        return name + (' + PZT' if self.pzt else '')


@dataclass(frozen=True)
class Table3Result:
    """rows: case (a) then (b), each quintic, quintic + PZT, GA, GA + PZT, ZV, ZVD, EI;
    ga: the GA's result (x: the knot deviations [rad]); design_mode: (f₁ [Hz], ζ₁) the
    shapers are designed on; modes: (case, pzt) -> (f [Hz], ζ) of the link's first mode in
    that case's loop after the move (:func:`loop_mode`; ('a', False) is design_mode);
    quintic_fitness: the GA's objective at δ = 0; settings."""

    rows: tuple[Table3Row, ...]
    ga: OptimResult
    design_mode: tuple[float, float]
    modes: dict[tuple[str, bool], tuple[float, float]]
    quintic_fitness: float
    settings: Table3Settings

    def row(self, case: str, move: str, pzt: bool = False) -> Table3Row:
        """The row of `move` on plant `case`; KeyError if absent."""
        for r in self.rows:
            if (r.case, r.move, r.pzt) == (case, move, pzt):
                return r
        raise KeyError((case, move, pzt))


def optimiser_problem(plant=None, loop: LoopSpec | None = None) -> MoveProblem:
    """The GA's problem: the [OptPZT] move on the nominal piezo_link, hub exact, PZT on."""
    plant = plant if plant is not None else build_plant('piezo_link')
    return MoveProblem(plant, KnotMove(), loop=loop or LoopSpec(ideal_hub=True, pzt=True))


def loop_mode(batch, near_hz: float) -> tuple[float, float]:
    """(f [Hz], ζ) of the lightest-damped pole pair within a factor 2 of near_hz of a batch
    simulator's linear loop after the move (`closed_loop_matrix`, z = e^{λ dt}): the link's
    first mode as that loop sees it."""
    z = np.linalg.eigvals(batch.closed_loop_matrix())
    lam = np.log(z[np.abs(z) > 1e-12].astype(complex)) / batch.spec.dt
    f = np.abs(lam) / (2 * math.pi)
    pick = (lam.imag > 0) & (f > near_hz / 2) & (f < 2 * near_hz)
    lam, f = lam[pick], f[pick]
    zeta = -lam.real / np.abs(lam)
    i = int(np.argmin(zeta))
    return float(f[i]), float(zeta[i])


def _references(move: KnotMove, t: np.ndarray, deviations: np.ndarray,
                shaped: list[shapers.Shaper], dt: float) -> tuple[np.ndarray, np.ndarray]:
    """q, v (rows: quintic, GA, then each shaped quintic) on the grid t, held after the end."""
    q, v, _ = KnotBasis(move, t).evaluate(np.vstack([np.zeros(move.n_knots), deviations]))
    rows_q, rows_v = [q[0], q[1]], [v[0], v[1]]
    base = KnotBasis(move, np.linspace(0.0, move.duration, 101)).trajectory(
        np.zeros(move.n_knots))
    for sh in shaped:
        tr = shapers.apply(sh, base, dt)
        k = min(int(np.sum(np.asarray(tr.times) < tr.times[-1] - 1e-9)), len(t))
        qs = np.full(len(t), move.q_goal)
        vs = np.zeros(len(t))
        qs[:k] = np.asarray(tr.positions)[:k, 0]
        vs[:k] = np.asarray(tr.velocities)[:k, 0]
        rows_q.append(qs)
        rows_v.append(vs)
    return np.array(rows_q), np.array(rows_v)


def _case_rows(case: str, plant, loop_off: LoopSpec, loop_on: LoopSpec, move: KnotMove,
               t: np.ndarray, q: np.ndarray, v: np.ndarray, ends: np.ndarray,
               names: list[str]) -> list[Table3Row]:
    off = batch_for(plant, loop_off).simulate(q, v, move.q_start)
    on = batch_for(plant, loop_on).simulate(q[:2], v[:2], move.q_start)
    volts = GAUGE_VOLTS_PER_MICROSTRAIN

    def figures(strain: np.ndarray, end: float) -> tuple[float, float]:
        after = t >= end - 1e-9
        peak = float(np.max(np.abs(strain[after]))) * volts
        return peak, settling_time(t, strain * volts, SETTLE_VOLTS, end)
    ref_peak = figures(off.strain[0], ends[0])[0]
    rows = []
    for i, name in enumerate(names):
        runs = [(False, off, i)] + ([(True, on, i)] if i < 2 else [])
        for pzt, res, j in runs:
            peak, settle = figures(res.strain[j], ends[i])
            rows.append(Table3Row(case, name, pzt, peak, 100.0 * peak / ref_peak, settle,
                                  float(ends[i] - move.duration),
                                  float(np.max(np.abs(res.voltage[j])))))
    order = {('quintic', False): 0, ('quintic', True): 1, ('GA', False): 2, ('GA', True): 3}
    rows.sort(key=lambda r: order.get((r.move, r.pzt), 4 + names.index(r.move)))
    return rows


def run_table3(settings: Table3Settings = Table3Settings(),
               on_generation: Callable[[int, float, float], None] | None = None
               ) -> Table3Result:
    """Run the GA on the optimiser's model and evaluate every move on plants (a) and (b)
    (module docstring). on_generation(g, best, mean): after each GA generation (a progress
    bar). Raises Table3SpecError / ConfigError for bad settings."""
    s = settings
    nominal = build_plant('piezo_link')
    problem = optimiser_problem(nominal)
    lo, hi = problem.bounds
    ga = run_ga(problem.fitness, lo, hi, s.ga, seed_individuals=np.zeros((1, problem.n)),
                on_generation=on_generation)
    f, z = clamped_modes(nominal)
    design = (float(f[0]), float(z[0]))
    shaped = [shapers.design(k, design[0], design[1], s.vtol) for k in SHAPER_KINDS]
    move, dt = problem.move, problem.loop.dt
    t = np.arange(int(round(s.horizon / dt))) * dt
    q, v = _references(move, t, ga.x[None], shaped, dt)
    ends = np.array([move.duration, move.duration] + [move.duration + sh.duration
                                                      for sh in shaped])
    names = ['quintic', 'GA', *SHAPER_KINDS]
    rig = perturbed_piezo_link(s.freq_scale, s.damping_scale)
    cases = {'a': (nominal, LoopSpec(ideal_hub=True), LoopSpec(ideal_hub=True, pzt=True)),
             'b': (rig, LoopSpec(bandwidth_hz=s.bandwidth_hz),
                   LoopSpec(bandwidth_hz=s.bandwidth_hz, pzt=True))}
    rows, modes = [], {}
    for case, (plant, off, on) in cases.items():
        rows += _case_rows(case, plant, off, on, move, t, q, v, ends, names)
        for pzt, loop in ((False, off), (True, on)):
            modes[(case, pzt)] = loop_mode(batch_for(plant, loop), design[0])
    return Table3Result(tuple(rows), ga, design, modes, problem.quintic_fitness, s)
