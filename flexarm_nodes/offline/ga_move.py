"""The [OptPZT] §3–4 optimal point-to-point move: fitness of knot deviations, for a whole
population at once.

Fitness of a move q(t; δ) (:mod:`.knot_move`) simulated in the closed loop
(:mod:`.batch_sim`: velocity loop, optionally the L-type PZT feedback; with
`LoopSpec.ideal_hub` the hub follows the move exactly, :mod:`.prescribed_hub`):

    J(δ) = w_move ∫_0^T E_v dt + w_residual ∫_T^∞ E_v dt + penalty(δ)

E_v the link's vibration energy [J]; the integrals are sums over the loop's samples times dt;
the residual part runs over `residual_window` s of simulation after T and the rest in closed
form (discrete Lyapunov equation, batch_sim), which is the energy until the vibration has
settled (past the paper's settling threshold the energy left is below 1e-4 of the residual).

Constraints:
  |θ̈_d| ≤ acceleration_limit — static penalty: penalty_weight · J_quintic · excess, with
  excess = max(0, max_t |θ̈_d(t)| / acceleration_limit − 1) of the planned move (J_quintic:
  the unpenalised fitness of δ = 0, so the penalty is commensurate with the objective);
  |V| ≤ voltage_limit — repair: the PZT law saturates at the limit (the plant clips too), so
  every evaluated move meets it; the unsaturated command is reported.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from flexarm_nodes.control.closed_loop import settling_time
from flexarm_nodes.models.lti_plant import LtiSingleLinkPlant
from flexarm_nodes.offline.batch_sim import LoopSpec
from flexarm_nodes.offline.knot_move import KnotBasis, KnotMove, MoveSpecError
from flexarm_nodes.offline.prescribed_hub import batch_for
from flexarm_nodes.parameters import param


@dataclass(frozen=True)
class FitnessSpec:
    """Weights, horizon and constraints of the fitness (module docstring)."""

    w_move: float = field(default=0.1, metadata=param(
        'weight of the vibration energy during the move', '', low=0.0, high=1e6))
    w_residual: float = field(default=1.0, metadata=param(
        'weight of the residual vibration energy after the move', '', low=0.0, high=1e6))
    residual_window: float = field(default=0.5, metadata=param(
        'simulated time after the move before the closed-form tail', 's', low=0.0,
        high=60.0))
    deviation_bound: float = field(default=0.1, metadata=param(
        'search range of each knot deviation, ±', 'rad', low=0.0, high=10.0))
    acceleration_limit: float = field(default=80.0, metadata=param(
        'joint acceleration limit |θ̈| of the planned move', 'rad/s²', low=0.01, high=1e5))
    penalty_weight: float = field(default=100.0, metadata=param(
        'static penalty per unit relative acceleration excess, in units of J_quintic', '',
        low=0.0, high=1e9))

    def __post_init__(self) -> None:
        for name in ('w_move', 'w_residual', 'residual_window', 'deviation_bound',
                     'acceleration_limit', 'penalty_weight'):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) \
                    or v < 0:
                raise MoveSpecError(f'{name} = {v!r}: expected a finite value >= 0')
        if self.w_move + self.w_residual <= 0:
            raise MoveSpecError('w_move = w_residual = 0: at least one weight must be > 0')
        if self.acceleration_limit <= 0 or self.deviation_bound <= 0:
            raise MoveSpecError(f'acceleration_limit = {self.acceleration_limit!r}, '
                                f'deviation_bound = {self.deviation_bound!r}: expected > 0')


@dataclass(frozen=True)
class FitnessParts:
    """Per individual (arrays of length P): the two energy integrals [J·s], the penalty,
    the total J, the planned peak |θ̈| [rad/s²], the peak |V| commanded before saturation and
    applied [V], whether the acceleration limit holds, and whether the closed-form tail is
    exact (no limit acted at its start)."""

    move: np.ndarray
    residual: np.ndarray
    penalty: np.ndarray
    total: np.ndarray
    peak_acceleration: np.ndarray
    peak_voltage_command: np.ndarray
    peak_voltage: np.ndarray
    feasible: np.ndarray
    tail_exact: np.ndarray


class MoveProblem:
    """The [OptPZT] move on an LTI single-link plant: `fitness(D)` for deviations D (P, n)
    in one batch simulation. Build once; the quintic's fitness is computed on construction.

    API for planners: `bounds`, `fitness`, `parts`, `trajectory(δ)` (a Trajectory to
    execute), `settling(δ)` (settling time of the root strain after the move)."""

    def __init__(self, plant: LtiSingleLinkPlant, move: KnotMove | None = None,
                 fitness: FitnessSpec | None = None, loop: LoopSpec | None = None) -> None:
        move, fitness, loop = move or KnotMove(), fitness or FitnessSpec(), loop or LoopSpec()
        self.move, self.spec, self.loop = move, fitness, loop
        self.batch = batch_for(plant, loop)
        dt = loop.dt
        self.n_move = int(math.ceil(move.duration / dt - 1e-9))
        n_after = int(round(fitness.residual_window / dt))
        self.t = np.arange(self.n_move + n_after) * dt
        self.basis = KnotBasis(move, self.t)
        self.fine = KnotBasis(move, np.linspace(0.0, move.duration, 1001))
        self.evaluations = 0
        zero = np.zeros((1, move.n_knots))
        self._penalty_scale = 0.0
        #: J of δ = 0 without penalty: the scale of the acceleration penalty
        self.penalty_scale = float(self.parts(zero).total[0])
        self._penalty_scale = self.penalty_scale
        #: J of the plain quintic (δ = 0), penalised if it breaks the acceleration limit
        self.quintic_fitness = float(self.parts(zero).total[0])

    @property
    def n(self) -> int:
        return self.move.n_knots

    @property
    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        b = self.spec.deviation_bound
        return np.full(self.n, -b), np.full(self.n, b)

    def _check(self, D) -> np.ndarray:
        D = np.atleast_2d(np.asarray(D, dtype=float))
        if D.ndim != 2 or D.shape[1] != self.n:
            raise MoveSpecError(f'deviations of shape {D.shape}: expected (population, '
                                f'{self.n})')
        if not np.all(np.isfinite(D)):
            raise MoveSpecError('deviations: non-finite values')
        return D

    def parts(self, D) -> FitnessParts:
        """The fitness and its parts for every row of D (P, n) [rad] (module docstring)."""
        D = self._check(D)
        s, dt = self.spec, self.loop.dt
        q, v, _ = self.basis.evaluate(D)
        r = self.batch.simulate(q, v, self.move.q_start, record=False)
        e_move = r.energy[:, :self.n_move].sum(axis=1) * dt
        e_res = r.energy[:, self.n_move:].sum(axis=1) * dt + self.batch.tail_energy(r.final)
        a_peak = np.max(np.abs(self.fine.evaluate(D)[2]), axis=1)
        excess = np.maximum(a_peak / s.acceleration_limit - 1.0, 0.0)
        pen = s.penalty_weight * self._penalty_scale * excess
        total = s.w_move * e_move + s.w_residual * e_res + pen
        self.evaluations += len(D)
        return FitnessParts(e_move, e_res, pen, total, a_peak, r.peak_voltage_command,
                            r.peak_voltage, excess == 0.0, ~r.clipped_last)

    def fitness(self, D) -> np.ndarray:
        """J for every row of D (P, n) — one batch simulation."""
        return self.parts(D).total

    def fitness_one_at_a_time(self, D) -> np.ndarray:
        """The same J, each row simulated alone (the reference for the batch speed-up)."""
        D = self._check(D)
        return np.concatenate([self.fitness(d[None]) for d in D])

    def trajectory(self, deviations, joint: str = 'hub', points: int = 101):
        """The move for one δ as a flexarm Trajectory (positions, velocities, accelerations)."""
        return self.fine.trajectory(self._check(deviations)[0], joint, points)

    def response(self, deviations, horizon: float = 12.0):
        """Long recorded simulation of one δ: (t, BatchResult) over `horizon` s."""
        D = self._check(deviations)[:1]
        t = np.arange(int(round(horizon / self.loop.dt))) * self.loop.dt
        q, v, _ = KnotBasis(self.move, t).evaluate(D)
        return t, self.batch.simulate(q, v, self.move.q_start, record=True)

    def settling(self, deviations, threshold: float = 1.0, horizon: float = 12.0) -> float:
        """Time after the move [s] at which |root strain| last exceeds `threshold` [µε]
        ([OptPZT]'s 0.1 V criterion is 1 µε on piezo_link); inf if not within horizon."""
        t, r = self.response(deviations, horizon)
        return settling_time(t, r.strain[0], threshold, self.move.duration)
